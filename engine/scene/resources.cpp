#include "engine/scene/resources.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace quicksand {
namespace {

std::optional<double> read_number(const std::string& path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max") return std::nullopt;
  try {
    return std::stod(word);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::optional<double> mem_available_kernel() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string key;
    double kib = 0.0;
    if (fields >> key >> kib && key == "MemAvailable:") return kib * 1024.0;
  }
  return std::nullopt;
}

std::string bytes_text(double b) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB"};
  int u = 0;
  while (b >= 1000.0 && u < 5) {
    b /= 1000.0;
    ++u;
  }
  std::ostringstream s;
  s.precision(3);
  s << b << ' ' << units[u];
  return s.str();
}

}  // namespace

std::int64_t grain_count(const Scene& scene) {
  return scene.grains.kind == GrainSource::Kind::generate
             ? scene.grains.count
             : static_cast<std::int64_t>(scene.grains.listed.size());
}

double memory_needed(const Scene& scene) {
  const double per_grain = scene.pore_water ? kBytesPerGrainWet : kBytesPerGrainDry;
  return kBaseBytes + static_cast<double>(grain_count(scene)) * per_grain;
}

// The page cache a cgroup holds (memory.stat's `file`): counted in memory.current, but the kernel
// gives it back before it refuses an allocation.
double cgroup_file_cache() {
  std::ifstream in("/sys/fs/cgroup/memory.stat");
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string key;
    double bytes = 0.0;
    if (fields >> key >> bytes && key == "file") return bytes;
  }
  return 0.0;
}

std::optional<double> memory_available() {
  std::optional<double> available = mem_available_kernel();
  // cgroup v2 (a container, a batch job): the group's limit less what it uses, its page cache aside.
  const std::optional<double> limit = read_number("/sys/fs/cgroup/memory.max");
  const std::optional<double> used = read_number("/sys/fs/cgroup/memory.current");
  if (limit && used) {
    const double left = std::max(0.0, *limit - std::max(0.0, *used - cgroup_file_cache()));
    available = available ? std::min(*available, left) : left;
  }
  return available;
}

void check_memory(const Scene& scene) {
  const std::int64_t n = grain_count(scene);
  const std::string what = scene.path + ": key 'grains." +
                           (scene.grains.kind == GrainSource::Kind::generate ? "count" : scene.grains.kind == GrainSource::Kind::file ? "file" : "list") +
                           "': " + std::to_string(n) + " grains";
  if (n > std::numeric_limits<std::int32_t>::max())
    throw SceneError(what + ": expected at most " +
                     std::to_string(std::numeric_limits<std::int32_t>::max()) +
                     " (the pore mesh and contact lists index grains with 32 bits)");
  const std::optional<double> available = memory_available();
  const double need = memory_needed(scene);
  if (!available || need <= *available) return;
  const double per_grain = scene.pore_water ? kBytesPerGrainWet : kBytesPerGrainDry;
  throw SceneError(what + " need about " + bytes_text(need) + " of memory (" + bytes_text(per_grain) +
                   " per grain" + (scene.pore_water ? " with pore water" : "") + "), and " +
                   bytes_text(*available) + " is available: expected at most about " +
                   std::to_string(static_cast<std::int64_t>(std::max(0.0, *available - kBaseBytes) / per_grain)) +
                   " grains on this machine");
}

}  // namespace quicksand
