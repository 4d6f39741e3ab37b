// The grain-grain contact law of docs/physics.md section 1 for one pair, with its parts kept apart (for
// tests, output and stress). It runs the batch kernel of contact_batch.hpp on a single lane, so
// there is one implementation of the law.
#pragma once

#include "engine/core/contact_batch.hpp"

namespace quicksand {

// History of a contact: the tangential (friction) and rolling spring elongations, m.
struct ContactSprings {
  Vec3 tangential;
  Vec3 rolling;
  bool operator==(const ContactSprings&) const = default;
};

// What a contact does to i (j receives -force).
struct PairResponse {
  Vec3 normal;    // n, unit, from i to j
  Vec3 force;     // total force on i
  Vec3 elastic;   // -kn delta n, on i
  Vec3 viscous;   // -m_e gamma_n v_n, on i
  Vec3 friction;  // the tangential part of force: the spring-slider's pull on i
  Vec3 torque_i, torque_j;
  double overlap = 0.0;  // delta, m
  double lever_i = 0.0;  // distance of the contact point from x_i along n, m
  bool sliding = false;
};

// Evaluates the pair, updating its springs; returns false (springs cleared) if it does not touch.
// `dashpot` is the pair's m_e gamma_n, N s/m (see Material::damping_factor).
template <bool Rolling>
inline bool evaluate_pair(const ContactConstants& c, const Vec3& xi, const Vec3& xj,
                          const Vec3& vi, const Vec3& vj, const Vec3& wi, const Vec3& wj,
                          double ri, double rj, double dashpot, Vec3& tangential,
                          Vec3& rolling, PairResponse& out) {
  ContactBatch<Rolling> b;
  b.add(xi, xj, vi, vj, wi, wj, ri, rj, dashpot, tangential, rolling);
  b.evaluate(c);
  tangential = b.tangential(0);
  if constexpr (Rolling) rolling = b.rolling(0);
  if (!b.touching(0)) return false;
  out.normal = (1.0 / norm(xj - xi)) * (xj - xi);
  out.force = b.force(0);
  out.overlap = b.overlap[0];
  out.lever_i = b.lever[0];
  out.elastic = (-c.kn * out.overlap) * out.normal;
  out.viscous = b.viscous_n[0] * out.normal;
  // From the force the kernel applied, not from the spring: tests compare it with -kt xi.
  out.friction = out.force - dot(out.force, out.normal) * out.normal;
  out.torque_i = b.torque_i(0);
  out.torque_j = b.torque_j(0);
  out.sliding = b.sliding[0] > 0.0;
  return true;
}

}  // namespace quicksand
