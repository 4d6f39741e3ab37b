// An engine state written by the project's snapshot writer, for the cross-checks of the filters
// against the engine's own measurements (engine/core/measure.hpp) on the same state.
#pragma once

#include <filesystem>

#include "engine/core/measure.hpp"
#include "engine/core/simulation.hpp"

namespace quicksand::test {

// The 2000-grain 5 kPa packing of tests/data in its fixed walls, 30 steps on from random
// velocities, so that friction forces and sliding contacts exist as well as normal ones.
Simulation stirred_packing();

// The sub-volumes both sides measure: the middle half of the box along each axis, and a sphere
// at the box's centre of 0.3 of its shortest side.
Region central_box(const Simulation& s);
Region central_sphere(const Simulation& s);

// Writes s into run_dir as a run directory (run.pvd, snapshots/) with the snapshot writer and
// returns the snapshot's .vtm.
std::filesystem::path write_run(const Simulation& s, const std::filesystem::path& run_dir);

}  // namespace quicksand::test
