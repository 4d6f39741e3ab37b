// The contact law of docs/physics.md section 1, evaluated for a batch of pairs at once: the inputs are
// gathered into lanes (structure of arrays), one branch-free loop computes every lane in SIMD,
// and the caller scatters the results in pair order. Every pair runs through this same code, so a
// pair's result does not depend on the batch, the lane or the thread it fell in.
#pragma once

#include <cmath>
#include <cstdint>

#include "engine/core/material.hpp"
#include "engine/core/vec3.hpp"

namespace quicksand {

// Constants of the law that do not change from pair to pair, evaluated once per step.
struct ContactConstants {
  double kn, kt, mu, rolling_kt, rolling_cap_factor, dt;  // dt: the springs' time increment
  static ContactConstants of(const Material& m, double dt) {
    return {m.kn, m.kt, m.mu, m.rolling_stiffness * m.kt, m.rolling_friction * m.mu, dt};
  }
};

template <bool Rolling>
struct ContactBatch {
  static constexpr int kLanes = 32;
  int size = 0;

  // Inputs, per lane.
  alignas(64) double bx[kLanes], by[kLanes], bz[kLanes];     // branch x_j - x_i
  alignas(64) double dvx[kLanes], dvy[kLanes], dvz[kLanes];  // v_i - v_j
  alignas(64) double wix[kLanes], wiy[kLanes], wiz[kLanes];
  alignas(64) double wjx[kLanes], wjy[kLanes], wjz[kLanes];
  alignas(64) double ri[kLanes], rj[kLanes], dashpot[kLanes];  // dashpot = m_e gamma_n
  // Springs: read, and written back (zero for a pair that no longer touches).
  alignas(64) double sx[kLanes], sy[kLanes], sz[kLanes];        // tangential
  alignas(64) double rsx[kLanes], rsy[kLanes], rsz[kLanes];     // rolling
  // Outputs: force on i (j gets the opposite), torques on i and j, the elastic normal force
  // magnitude and the overlap (0 when not touching), the lever |c - x_i|, sliding 0/1.
  alignas(64) double fx[kLanes], fy[kLanes], fz[kLanes];
  alignas(64) double tix[kLanes], tiy[kLanes], tiz[kLanes];
  alignas(64) double tjx[kLanes], tjy[kLanes], tjz[kLanes];
  alignas(64) double overlap[kLanes], lever[kLanes], sliding[kLanes];
  alignas(64) double viscous_n[kLanes];  // normal dashpot force along n on i, N (signed)
  alignas(64) double overlap_ratio[kLanes];  // overlap over the smaller radius

  bool full() const { return size == kLanes; }

  void add(const Vec3& xi, const Vec3& xj, const Vec3& vi, const Vec3& vj, const Vec3& wi,
           const Vec3& wj, double r_i, double r_j, double dash, const Vec3& tangential,
           const Vec3& rolling) {
    const int k = size++;
    bx[k] = xj.x - xi.x, by[k] = xj.y - xi.y, bz[k] = xj.z - xi.z;
    dvx[k] = vi.x - vj.x, dvy[k] = vi.y - vj.y, dvz[k] = vi.z - vj.z;
    wix[k] = wi.x, wiy[k] = wi.y, wiz[k] = wi.z;
    wjx[k] = wj.x, wjy[k] = wj.y, wjz[k] = wj.z;
    ri[k] = r_i, rj[k] = r_j, dashpot[k] = dash;
    sx[k] = tangential.x, sy[k] = tangential.y, sz[k] = tangential.z;
    if constexpr (Rolling) rsx[k] = rolling.x, rsy[k] = rolling.y, rsz[k] = rolling.z;
  }

  Vec3 force(int k) const { return {fx[k], fy[k], fz[k]}; }
  Vec3 torque_i(int k) const { return {tix[k], tiy[k], tiz[k]}; }
  Vec3 torque_j(int k) const { return {tjx[k], tjy[k], tjz[k]}; }
  Vec3 tangential(int k) const { return {sx[k], sy[k], sz[k]}; }
  Vec3 rolling(int k) const { return Rolling ? Vec3{rsx[k], rsy[k], rsz[k]} : Vec3{}; }
  bool touching(int k) const { return overlap[k] > 0.0; }

  // Evaluates every lane; lanes beyond `size` are padded with a pair far apart. Always inlined:
  // it is compiled at the instruction-set level of its caller (kernel_level.hpp).
  [[gnu::always_inline]] inline void evaluate(const ContactConstants& c) {
    for (int k = size; k < kLanes; ++k) {
      bx[k] = 1.0, by[k] = bz[k] = 0.0;
      dvx[k] = dvy[k] = dvz[k] = wix[k] = wiy[k] = wiz[k] = wjx[k] = wjy[k] = wjz[k] = 0.0;
      ri[k] = rj[k] = 0.25, dashpot[k] = 0.0;
      sx[k] = sy[k] = sz[k] = 0.0;
      if constexpr (Rolling) rsx[k] = rsy[k] = rsz[k] = 0.0;
    }
#pragma omp simd
    for (int k = 0; k < kLanes; ++k) lane(c, k);
  }

 private:
  // A spring brought into the tangent plane keeping its length, plus the increment, then capped:
  // its force -k s is limited to `cap` by shortening it (the slider).
  struct Spring {
    double x, y, z;     // new elongation
    double fx, fy, fz;  // its (capped) force
    bool slid;
  };
  [[gnu::always_inline]] static inline Spring spring(double x, double y, double z, double nx,
                                                     double ny, double nz, double ix, double iy,
                                                     double iz, double k, double cap) {
    const double before = x * x + y * y + z * z;
    const double along = x * nx + y * ny + z * nz;
    double px = x - along * nx, py = y - along * ny, pz = z - along * nz;
    const double after = px * px + py * py + pz * pz;
    // Computed in every lane and selected (no branches: the loop stays vectorised).
    const double root = std::sqrt(before / (after > 0.0 ? after : 1.0));
    const double keep = ((before > 0.0) & (after > 0.0)) ? root : 1.0;
    px = px * keep + ix, py = py * keep + iy, pz = pz * keep + iz;
    const double gx = -k * px, gy = -k * py, gz = -k * pz;
    const double f2 = gx * gx + gy * gy + gz * gz;
    const bool slide = f2 > cap * cap;
    const double capped = cap / std::sqrt(f2 > 0.0 ? f2 : 1.0);
    const double scale = slide ? capped : 1.0;
    return {px * scale, py * scale, pz * scale, gx * scale, gy * scale, gz * scale, slide};
  }

  [[gnu::always_inline]] inline void lane(const ContactConstants& c, int k) {
    const double d2 = bx[k] * bx[k] + by[k] * by[k] + bz[k] * bz[k];
    const double reach = ri[k] + rj[k];
    const bool touch = d2 < reach * reach;
    const double d = std::sqrt(d2);
    const double inv_d = 1.0 / d;
    const double nx = bx[k] * inv_d, ny = by[k] * inv_d, nz = bz[k] * inv_d;
    const double delta = touch ? reach - d : 0.0;
    // Contact point on the plane of the intersection circle, a from x_i; lever arms a n, (a-d) n.
    const double a = 0.5 * (ri[k] * ri[k] - rj[k] * rj[k] + d2) * inv_d;
    const double da = d - a;
    const double mx = a * wix[k] + da * wjx[k], my = a * wiy[k] + da * wjy[k],
                 mz = a * wiz[k] + da * wjz[k];
    // v_rel = v_i - v_j + (a w_i + (d - a) w_j) x n
    const double vrx = dvx[k] + (my * nz - mz * ny), vry = dvy[k] + (mz * nx - mx * nz),
                 vrz = dvz[k] + (mx * ny - my * nx);
    const double vn = vrx * nx + vry * ny + vrz * nz;
    const double fn = c.kn * delta;  // elastic normal force magnitude; the caps use it alone
    const double viscous = -dashpot[k] * vn;
    const Spring t = spring(sx[k], sy[k], sz[k], nx, ny, nz, c.dt * (vrx - vn * nx),
                            c.dt * (vry - vn * ny), c.dt * (vrz - vn * nz), c.kt, c.mu * fn);
    const double ffx = t.fx, ffy = t.fy, ffz = t.fz;
    const double normal = viscous - fn;  // along n, on i
    // Torques: r_i x F_f = a n x F_f on i; r_j x (-F_f) = (d - a) n x F_f on j.
    const double cx = ny * ffz - nz * ffy, cy = nz * ffx - nx * ffz, cz = nx * ffy - ny * ffx;
    double t_ix = a * cx, t_iy = a * cy, t_iz = a * cz;
    double t_jx = da * cx, t_jy = da * cy, t_jz = da * cz;
    if constexpr (Rolling) {
      // v_r = R_e (w_i - w_j) x n; torques with each grain's own radius (Eq. 9).
      const double re = ri[k] * rj[k] / reach;
      const double ux = wix[k] - wjx[k], uy = wiy[k] - wjy[k], uz = wiz[k] - wjz[k];
      const double s = c.dt * re;
      const Spring r = spring(rsx[k], rsy[k], rsz[k], nx, ny, nz, s * (uy * nz - uz * ny),
                              s * (uz * nx - ux * nz), s * (ux * ny - uy * nx), c.rolling_kt,
                              c.rolling_cap_factor * fn);
      const double qx = ny * r.fz - nz * r.fy, qy = nz * r.fx - nx * r.fz, qz = nx * r.fy - ny * r.fx;
      t_ix += ri[k] * qx, t_iy += ri[k] * qy, t_iz += ri[k] * qz;
      t_jx -= rj[k] * qx, t_jy -= rj[k] * qy, t_jz -= rj[k] * qz;
      rsx[k] = touch ? r.x : 0.0, rsy[k] = touch ? r.y : 0.0, rsz[k] = touch ? r.z : 0.0;
    }
    // A pair that does not touch exerts nothing and loses its history.
    const double on = touch ? 1.0 : 0.0;
    fx[k] = on * (normal * nx + ffx), fy[k] = on * (normal * ny + ffy), fz[k] = on * (normal * nz + ffz);
    tix[k] = on * t_ix, tiy[k] = on * t_iy, tiz[k] = on * t_iz;
    tjx[k] = on * t_jx, tjy[k] = on * t_jy, tjz[k] = on * t_jz;
    sx[k] = touch ? t.x : 0.0, sy[k] = touch ? t.y : 0.0, sz[k] = touch ? t.z : 0.0;
    overlap[k] = delta;
    overlap_ratio[k] = delta / (ri[k] < rj[k] ? ri[k] : rj[k]);
    lever[k] = a;
    sliding[k] = (touch & t.slid) ? 1.0 : 0.0;
    viscous_n[k] = on * viscous;
  }
};

}  // namespace quicksand
