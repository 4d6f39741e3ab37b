// What a scene needs of the machine, checked before anything large is allocated: a scene whose
// grains cannot fit in memory is refused at once, naming what it would need and what there is.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "engine/scene/scene.hpp"

namespace quicksand {

// The peak memory of a run (docs/reliability.md, "Memory"): the libraries, then per grain the
// grains, their neighbour list and contacts, the snapshot in memory, and with pore water its
// Delaunay build (CGAL), cells and parts: about twice the measured cost, for denser samples'
// contacts (the measurement is in that section).
inline constexpr double kBaseBytes = 100e6;
inline constexpr double kBytesPerGrainDry = 1.5e3;
inline constexpr double kBytesPerGrainWet = 4.5e3;

std::int64_t grain_count(const Scene& scene);
// The peak memory (bytes) a run of the scene needs, wet if it has pore water.
double memory_needed(const Scene& scene);

// Bytes this process may still use: the kernel's MemAvailable, or less where a cgroup (a
// container, a batch job) limits the process.
std::optional<double> memory_available();

// SceneError naming the scene's grain count, the memory it needs and what the machine has, when
// it needs more than is available (or more grains than the engine's 32-bit indices hold).
void check_memory(const Scene& scene);

}  // namespace quicksand
