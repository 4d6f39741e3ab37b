// run.json's content (docs/architecture.md, "Run directory"): what a run was set up as and the
// state it ended in. The runner adds the outcome, the pore water's set-up and the timing.
#pragma once

#include <nlohmann/json.hpp>

#include "engine/scene/scene.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"

namespace quicksand {

// The resolved scene and the settings the state runs with (dt, its limit, walls, box).
nlohmann::json describe_run(const Scene& scene, const Simulation& s, const StableStep& stable);
// run.json's "final": energies, unbalanced force, Cn, wall stresses, box, homogeneity, and the pore
// water's measures when the state has pore water.
nlohmann::json final_measures(const Simulation& s);
// A grading curve as run.json holds it: {"diameter": [m...], "passing": [fraction...]}.
nlohmann::json describe(const Grading& g);

}  // namespace quicksand
