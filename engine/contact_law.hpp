// The grain-grain contact law of PHYSICS.md section 1, for one pair. Inline so that the pair loop
// (contact_forces.cpp) keeps only what it stores, and tests can call it on hand-built pairs.
#pragma once

#include <cmath>

#include "engine/material.hpp"
#include "engine/vec3.hpp"

namespace quicksand {

// History of a contact: the tangential (friction) and rolling spring elongations, m.
struct ContactSprings {
  Vec3 tangential;
  Vec3 rolling;
  bool operator==(const ContactSprings&) const = default;
};

// What a contact does to i (j receives -force_on_i). Parts kept apart for output and stress.
struct PairResponse {
  Vec3 normal;        // n, unit, from i to j
  Vec3 elastic;       // -kn delta n, on i
  Vec3 viscous;       // -m_e gamma_n v_n, on i
  Vec3 friction;      // spring-slider force on i
  Vec3 torque_i, torque_j;
  double overlap = 0.0;      // delta, m
  double lever_i = 0.0;      // |c - x_i| (distance of the contact point from x_i), m
  bool sliding = false;
  Vec3 force_on_i() const { return elastic + viscous + friction; }
};

// Constants of the law that do not change from pair to pair, evaluated once per step.
struct ContactConstants {
  double kn, kt, mu, damping_factor, rolling_kt, rolling_cap_factor, dt;
  static ContactConstants of(const Material& m, double dt) {
    return {m.kn, m.kt, m.mu, m.damping_factor(), m.rolling_stiffness * m.kt,
            m.rolling_friction * m.mu, dt};
  }
};

// Brings a spring into the current tangent plane keeping its length, then adds the increment.
inline void advance_spring(Vec3& spring, const Vec3& n, const Vec3& increment) {
  const double before = norm2(spring);
  if (before > 0.0) {
    spring -= dot(spring, n) * n;
    const double after = norm2(spring);
    if (after > 0.0) spring *= std::sqrt(before / after);
  }
  spring += increment;
}

// Caps the spring force -k s at `cap`, shortening the spring to match (the slider).
inline bool cap_spring(Vec3& spring, Vec3& force, double cap) {
  const double f2 = norm2(force);
  if (f2 <= cap * cap) return false;
  const double scale = cap / std::sqrt(f2);
  force *= scale;
  spring *= scale;  // so that force = -k spring still holds: |spring| = cap / k
  return true;
}

// Evaluates the pair if it overlaps, updating its springs; returns false (nothing touched) if not.
// `dashpot` is the pair's m_e gamma_n, N s/m (see Material::damping_factor).
template <bool Rolling>
inline bool evaluate_pair(const ContactConstants& c, const Vec3& xi, const Vec3& xj,
                          const Vec3& vi, const Vec3& vj, const Vec3& wi, const Vec3& wj,
                          double ri, double rj, double dashpot, Vec3& tangential,
                          Vec3& rolling, PairResponse& out) {
  const Vec3 branch = xj - xi;
  const double d2 = norm2(branch);
  const double reach = ri + rj;
  if (d2 >= reach * reach) return false;
  const double d = std::sqrt(d2);
  const double inv_d = 1.0 / d;
  const Vec3 n = inv_d * branch;
  const double delta = reach - d;
  // Contact point on the plane of the intersection circle, a from x_i; lever arms a n and (a-d) n.
  const double a = 0.5 * (ri * ri - rj * rj + d2) * inv_d;
  const Vec3 v_rel = vi - vj + cross(a * wi + (d - a) * wj, n);
  const double vn = dot(v_rel, n);
  const Vec3 vt = v_rel - vn * n;

  const double fn = c.kn * delta;  // elastic normal force magnitude, caps use it alone
  out.normal = n;
  out.overlap = delta;
  out.lever_i = a;
  out.elastic = (-fn) * n;
  out.viscous = (-dashpot * vn) * n;

  advance_spring(tangential, n, c.dt * vt);
  out.friction = (-c.kt) * tangential;
  out.sliding = cap_spring(tangential, out.friction, c.mu * fn);
  const Vec3 n_x_ff = cross(n, out.friction);
  out.torque_i = a * n_x_ff;          // r_i x F_f with r_i = a n
  out.torque_j = (d - a) * n_x_ff;    // r_j x (-F_f) with r_j = (a - d) n

  if constexpr (Rolling) {
    const double re = ri * rj / reach;
    advance_spring(rolling, n, (c.dt * re) * cross(wi - wj, n));
    Vec3 f_roll = (-c.rolling_kt) * rolling;
    cap_spring(rolling, f_roll, c.rolling_cap_factor * fn);
    const Vec3 n_x_fr = cross(n, f_roll);  // Eq. 9 with each grain's own radius
    out.torque_i += ri * n_x_fr;
    out.torque_j -= rj * n_x_fr;
  }
  return true;
}

}  // namespace quicksand
