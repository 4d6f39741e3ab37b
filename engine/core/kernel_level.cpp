#include "engine/core/kernel_level.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace quicksand {

std::string_view name(KernelLevel level) {
  switch (level) {
    case KernelLevel::native: return "native";
    case KernelLevel::x86_64: return "x86-64";
    case KernelLevel::x86_64_v3: return "x86-64-v3";
    case KernelLevel::x86_64_v4: return "x86-64-v4";
  }
  return "unknown";
}

std::vector<KernelLevel> runnable_kernel_levels() {
#if defined(QUICKSAND_DISPATCH)
  std::vector<KernelLevel> levels{KernelLevel::x86_64};
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v3")) levels.push_back(KernelLevel::x86_64_v3);
  if (__builtin_cpu_supports("x86-64-v4")) levels.push_back(KernelLevel::x86_64_v4);
  return levels;
#else
  return {KernelLevel::native};
#endif
}

KernelLevel default_kernel_level() {
  const std::vector<KernelLevel> levels = runnable_kernel_levels();
  const char* asked = std::getenv("QUICKSAND_KERNEL");
  if (!asked || !*asked) return levels.back();
  const auto at = std::find_if(levels.begin(), levels.end(),
                               [&](KernelLevel l) { return name(l) == asked; });
  if (at != levels.end()) return *at;
  std::string runnable;
  for (KernelLevel l : levels) runnable += (runnable.empty() ? "" : ", ") + std::string(name(l));
  throw std::invalid_argument("QUICKSAND_KERNEL=" + std::string(asked) +
                              ": expected one of the kernel levels this build and CPU run: " +
                              runnable);
}

}  // namespace quicksand
