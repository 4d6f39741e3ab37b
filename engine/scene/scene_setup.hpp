// Builds the initial state a scene describes, checking what only the grains can tell: that they
// fit the box, that listed grains do not overlap, and that the time step is stable.
#pragma once

#include <memory>

#include "engine/core/random.hpp"
#include "engine/scene/scene.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/stability.hpp"

namespace quicksand {
namespace pore {
struct MeshReport;
}

// Fills s with the scene's grains, material and walls (SceneError on what cannot be run).
void build_state(const Scene& scene, Rng& rng, Simulation& s);
// Settings of the scene that apply to a state however it was made (fresh or from a checkpoint):
// material, wall control, servo gain and skin: what listing the contacts needs.
void apply_settings(const Scene& scene, Simulation& s);
// The time step: run.dt checked against the stability limit, or dt_safety times the limit, and the
// servo's default speed cap (which follows dt). The limit includes the force terms' stiffness
// (pore water), so this comes after the force terms are attached. Returns the limit it checked.
StableStep apply_time_step(const Scene& scene, Simulation& s);
// The scene's pore water built on the grains (PoreWaterTerm::build); a mesh the grains cannot make
// (too few, coplanar or duplicate centres, every cell a wall cell) is bad input: a SceneError
// naming the scene file and [pore_water].
std::unique_ptr<PoreWaterTerm> build_pore_water(const Scene& scene, const Grains& g, const Box& box,
                                                pore::MeshReport* report);

// A fresh state of the scene in the run's order: the grains built and their settings applied,
// sorted (the pore mesh holds their final indices), the pore water built on them and the forces
// evaluated with it, then the time step. `mesh` receives the pore mesh's report (may be null).
StableStep set_up(const Scene& scene, Rng& rng, Simulation& s, pore::MeshReport* mesh = nullptr);

}  // namespace quicksand
