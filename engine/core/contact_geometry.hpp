// The contacts of a state as the measurements and the contact records see them: which listed pairs
// touch, with their branch, overlap, contact point and elastic forces, and which grains press on
// which wall. One enumeration for measure.cpp and contact_records.cpp, so both count the same
// contacts with the same forces.
#pragma once

#include <cmath>
#include <cstddef>

#include "engine/core/simulation.hpp"

namespace quicksand {

// Listed pair p from the state alone: the elastic normal force kn delta n and the friction force
// kt xi that i exerts on j (friction on i is -kt xi, the stored spring being already capped).
struct PairContact {
  bool touching;
  Vec3 normal_force, friction_force;
  Vec3 branch;  // x_j - x_i, m
  double overlap;  // m
  Vec3 force() const { return normal_force + friction_force; }
};

// A sliding contact's spring was scaled to its cap in the last evaluation, so its force equals the
// cap up to a few roundings; a sticking one is below it by far more than this.
inline constexpr double kCapTolerance = 1e-9;
inline bool at_cap(double force, double cap) { return force >= (1.0 - kCapTolerance) * cap; }

inline PairContact pair_contact(const Simulation& s, std::size_t p) {
  const Grains& g = s.grains;
  const auto i = s.contacts().first()[p], j = s.contacts().second()[p];
  const Vec3 b = g.position[j] - g.position[i];
  const double d = norm(b);
  const double overlap = g.radius[i] + g.radius[j] - d;
  if (!(overlap > 0.0)) return {false, {}, {}, b, 0.0};
  const Vec3 n = (1.0 / d) * b;
  return {true, (s.material.kn * overlap) * n, s.material.kt * s.contacts().tangential_springs()[p],
          b, overlap};
}

// Contact point of listed pair p (docs/physics.md section 1): on the plane of the intersection circle,
// (R_i^2 - R_j^2 + d^2) / (2 d) from x_i along the branch.
inline Vec3 contact_point(const Simulation& s, std::size_t p, const Vec3& branch) {
  const Grains& g = s.grains;
  const auto i = s.contacts().first()[p], j = s.contacts().second()[p];
  const double d2 = norm2(branch), d = std::sqrt(d2);
  const double a = 0.5 * (g.radius[i] * g.radius[i] - g.radius[j] * g.radius[j] + d2) / d;
  return g.position[i] + (a / d) * branch;
}

// A grain pressing on wall w: `normal` is the wall's outward normal, `gap` the distance of the
// centre from the plane (the contact point is x + gap normal), overlap = R - gap > 0.
struct WallContact {
  int wall;
  Vec3 normal;
  double gap, overlap;  // m
};

// Calls visit(WallContact) for every wall grain i presses on, in wall order.
template <class Visit>
void for_each_wall_contact(const Simulation& s, std::size_t i, Visit&& visit) {
  const Vec3& x = s.grains.position[i];
  for (int w = 0; w < Box::kWalls; ++w) {
    const double gap = s.box.gap(w, x);
    const double overlap = s.grains.radius[i] - gap;
    if (!(overlap > 0.0)) continue;
    Vec3 normal;
    normal[Box::axis(w)] = Box::outward(w);
    visit(WallContact{w, normal, gap, overlap});
  }
}

}  // namespace quicksand
