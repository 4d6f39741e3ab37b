// The stable time step ("the stability limit" dt_crit, docs/physics.md section 2).
#pragma once

#include "engine/core/grains.hpp"
#include "engine/core/material.hpp"

namespace quicksand {

// Stiffest mode of a grain of the smallest mass m (radius r), held by kCoordination springs against
// immovable neighbours. Per spring the effective inverse mass is 1/m for the normal spring and
// 1/m + r^2/I = 3.5/m for the tangential spring acting through the lever r (the rolling spring acts
// on rotation alone: r^2/I = 2.5/m with beta kt). dt_crit = 2 / omega_max. For the paper's grains
// this gives 0.44 sqrt(m_min/Kn), inside docs/physics.md's 0.4-0.5 for 6-12 neighbours.
inline constexpr double kCoordination = 6.0;

struct StableStep {
  double dt_crit = 0.0;          // s
  double omega2_contacts = 0.0;  // 1/s^2, from the contact springs
  double omega2_force_terms = 0.0;  // 1/s^2, from the extra force terms (pore water)
};

// `extra_omega2` is the largest stiffness-over-mass of the extra force terms (ForceTerm).
StableStep stable_step(const Grains& g, const Material& m, double extra_omega2 = 0.0);

}  // namespace quicksand
