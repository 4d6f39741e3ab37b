// The instruction-set level the contact kernel (the pair loop of contacts.cpp) runs at. A portable
// build (QUICKSAND_NATIVE off, x86-64, GCC) compiles it once per x86-64 level and runs the best one
// the CPU has; QUICKSAND_KERNEL=x86-64|x86-64-v3|x86-64-v4 in the environment asks for another. A
// native build (-march=native) has the one level "native". The engine is compiled with
// -ffp-contract=off (no fused multiply-add), so every level performs the same IEEE operations and
// a run gives the same bits at every level and in a native build.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace quicksand {

enum class KernelLevel { native, x86_64, x86_64_v3, x86_64_v4 };

std::string_view name(KernelLevel level);

// The levels this build has and this CPU runs, lowest first.
std::vector<KernelLevel> runnable_kernel_levels();

// QUICKSAND_KERNEL's level if it is set (std::invalid_argument if this build or CPU has no such
// level), else the last of runnable_kernel_levels().
KernelLevel default_kernel_level();

}  // namespace quicksand
