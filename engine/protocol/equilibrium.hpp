// When a sample is at rest, and the settling damping that helps it get there (docs/physics.md
// section 5): what `until = "equilibrium"` and `[run] damping` act on.
#pragma once

#include <ostream>
#include <string>

#include "engine/core/measure.hpp"
#include "engine/scene/scene.hpp"
#include "engine/core/simulation.hpp"

namespace quicksand {

// Every servo wall within the stress tolerance of its target, the load-carrying grains' kinetic
// energy and the unbalanced force ratio below their limits; `e` are the state's energies.
bool at_equilibrium(const Simulation& s, const EquilibriumCriteria& c, const Energies& e);

// [run] damping (Simulation::damping) acts from the first check at which the servo holds its
// stress: the squeeze of a loose cloud is not slowed, nor its structure changed, only the
// settling of the packing it makes. Checked on the absolute step, so a restart switches it on
// where the uninterrupted run would. Logs when it switches on.
void settle(Simulation& s, const Scene& scene, std::ostream& log);

// Which of the at-rest criteria a state misses, with its value and limit, and what to do.
std::string rest_report(const Simulation& s, const Scene& scene);

}  // namespace quicksand
