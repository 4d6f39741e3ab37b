// Measurements as pure functions of the state (PHYSICS.md section 4), for tests, the recorder and
// stop conditions. Sums go through deterministic_sum, so they do not depend on the thread count.
#pragma once

#include <Eigen/Core>

#include "engine/simulation.hpp"

namespace quicksand {

struct Energies {
  double kinetic = 0.0;  // J, translation + rotation
  double contact = 0.0;  // J, normal, tangential and rolling springs of grain-grain contacts
  double wall = 0.0;     // J, normal springs of wall contacts
  double stages = 0.0;   // J, stored by the extra stages (pore water)
  double total() const { return kinetic + contact + wall + stages; }
};
Energies energies(const Simulation& s);

Vec3 linear_momentum(const Grains& g);
Vec3 angular_momentum(const Grains& g);  // about the origin, orbital + spin

// Love-Weber / Christoffersen sum of f (outer) b over the grain-grain contacts (f the elastic
// normal + friction force i exerts on j, b = x_j - x_i) and, with walls, the wall contacts (f the
// force of the grain on the wall, b from the centre to the contact point on the plane). Divided by
// the box volume and symmetrised: the effective stress, compression positive, Pa.
Eigen::Matrix3d contact_stress(const Simulation& s, bool with_walls = true);
// Diagonal stress tensor from the wall forces (force on a wall over its current area), Pa.
Eigen::Matrix3d wall_stress(const Box& box);

// Mean resultant force on the free grains over the mean grain-grain contact force.
double unbalanced_force_ratio(const Simulation& s);

// Pressure p = tr/3 and deviator q of PHYSICS.md Eqs. 1-2 from a stress tensor.
struct StressInvariants {
  double p, q;
};
StressInvariants invariants(const Eigen::Matrix3d& sigma);

}  // namespace quicksand
