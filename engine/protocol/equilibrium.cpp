#include "engine/protocol/equilibrium.hpp"

#include <algorithm>
#include <cmath>

#include "engine/core/format.hpp"
#include "engine/core/sample_response.hpp"

namespace quicksand {
namespace {

// Every servo wall within the stress tolerance of its target.
bool stress_reached(const Simulation& s, const EquilibriumCriteria& c) {
  for (int w = 0; w < Box::kWalls; ++w) {
    const Wall& wall = s.box.walls[w];
    if (wall.control == WallControl::servo &&
        std::abs(s.box.stress(w) - wall.target_stress) > c.stress_tolerance * wall.target_stress)
      return false;
  }
  return true;
}

// Whether the servo walls hold what they control: their own stress, or in an affine step the
// sample's mean stress (Box::hold_sample_stress), which the walls' reaches only once it is at rest.
bool servo_holds(const Simulation& s, const EquilibriumCriteria& c) {
  if (!s.box.affine) return stress_reached(s, c);
  const ServoAxes servo = s.box.servo_axes();
  if (servo.axes == 0) return true;
  return std::abs(servo.mean_excess(sample_response(s))) <= c.stress_tolerance * servo.mean_target;
}

}  // namespace

void settle(Simulation& s, const Scene& scene, std::ostream& log) {
  if (scene.damping <= 0.0 || s.damping > 0.0 || !servo_holds(s, scene.equilibrium)) return;
  s.damping = scene.damping;
  log << "quicksand: the " << (s.box.affine ? "sample holds its" : "walls hold their") << " stress at step "
      << s.step << ": damping " << s.damping << " /s from now on\n";
}

bool at_equilibrium(const Simulation& s, const EquilibriumCriteria& c, const Energies& e) {
  if (!stress_reached(s, c)) return false;
  const double elastic = e.contact + e.wall;
  return elastic > 0.0 && skeleton_kinetic_energy(s) < c.kinetic_ratio * elastic &&
         unbalanced_force_ratio(s) < c.unbalanced;
}

std::string rest_report(const Simulation& s, const Scene& scene) {
  const EquilibriumCriteria& c = scene.equilibrium;
  double worst = 0.0;
  for (int w = 0; w < Box::kWalls; ++w) {
    const Wall& wall = s.box.walls[w];
    if (wall.control == WallControl::servo && wall.target_stress > 0.0)
      worst = std::max(worst, std::abs(s.box.stress(w) / wall.target_stress - 1.0));
  }
  const Energies e = energies(s);
  const double elastic = e.contact + e.wall;
  const double kinetic = skeleton_kinetic_energy(s) / elastic;
  const double unbalanced = unbalanced_force_ratio(s);
  std::string out = "not at rest: walls within " + digits(100 * worst) + "% of their targets (limit " +
                    digits(100 * c.stress_tolerance) + "%), ";
  if (!(elastic > 0.0)) return out + "no contact carries load yet";
  out += "unbalanced force ratio " + digits(unbalanced) + " (limit " + digits(c.unbalanced) +
         "), kinetic energy of the load-carrying grains " + digits(kinetic) + " of the elastic (limit " +
         digits(c.kinetic_ratio) + ")";
  if (kinetic >= c.kinetic_ratio)
    out += std::string("; grains in light contact lose their spin only by sliding: a settling ") +
           "damping (" + (scene.damping > 0.0 ? "higher than " + digits(scene.damping) + " /s" : "e.g. 1e4 /s") +
           ", [run] damping, or [compression] damping in a triaxial scene) brings such a sample to rest";
  return out;
}

}  // namespace quicksand
