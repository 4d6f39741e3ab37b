// One cell holding water: the nodal forces against the volume's derivatives (docs/physics.md section 3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/pore/pore_constraint.hpp"
#include "pore_test_support.hpp"

namespace quicksand::pore {
namespace {

using test::det_volume;

constexpr double kKw = 2.0e6;  // Pa

// An irregular, positively oriented tetrahedron away from the origin (so torques are not trivial).
std::vector<Vec3> reference_cell() {
  return {{0.1, 0.05, 0.0}, {1.2, 0.1, -0.1}, {0.2, 0.9, 0.15}, {0.3, 0.2, 1.1}};
}

PoreConstraint one_cell(const std::vector<Vec3>& x) {
  const double v0 = det_volume(x[0], x[1], x[2], x[3]);
  return PoreConstraint(make_pore_mesh({{0, 1, 2, 3}}, {0}, {v0}, 1, 4), kKw, 4);
}

std::vector<Vec3> pore_forces(PoreConstraint& pc, const std::vector<Vec3>& x) {
  std::vector<Vec3> f(x.size());
  pc.add_forces(x, /*box_volume=*/0.0, f);  // hull-only: no layer reads it
  return f;
}

TEST(PoreCell, ForceIsPressureTimesVolumeGradient) {
  const std::vector<Vec3> x0 = reference_cell();
  PoreConstraint pc = one_cell(x0);
  const std::vector<Vec3> x = {
      {0.12, 0.04, 0.01}, {1.15, 0.12, -0.08}, {0.22, 0.86, 0.14}, {0.29, 0.21, 1.05}};
  const std::vector<Vec3> f = pore_forces(pc, x);
  const double v0 = det_volume(x0[0], x0[1], x0[2], x0[3]);
  const double v = det_volume(x[0], x[1], x[2], x[3]);
  const double u = pc.part_pressure(0);
  // u = -Kw (V - V0) / V0 to rounding (1e-12 relative): a guard of the definition, the volumes from
  // Eigen determinants; CompressionRaisesPressureAndPushesNodesApart checks a hand case.
  EXPECT_NEAR(u, -kKw * (v - v0) / v0, 1e-12 * kKw);
  ASSERT_GT(std::abs(u), 1e3);
  // V is affine in each coordinate, so a central difference is exact up to rounding: h = 1e-4
  // leaves ~1e-12 of rounding; the asked tolerance is 1e-6 of the largest force component.
  const double h = 1e-4;
  double largest = 0.0;
  for (const Vec3& fk : f)
    largest = std::max({largest, std::abs(fk.x), std::abs(fk.y), std::abs(fk.z)});
  for (int k = 0; k < 4; ++k) {
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<Vec3> plus = x, minus = x;
      plus[k][axis] += h;
      minus[k][axis] -= h;
      const double dv = (det_volume(plus[0], plus[1], plus[2], plus[3]) -
                         det_volume(minus[0], minus[1], minus[2], minus[3])) /
                        (2 * h);
      EXPECT_NEAR(f[k][axis], u * dv, 1e-6 * largest) << "corner " << k << " axis " << axis;
    }
  }
}

TEST(PoreCell, ForcesBalanceAndVolumeGradientMoment) {
  const std::vector<Vec3> x0 = reference_cell();
  PoreConstraint pc = one_cell(x0);
  std::vector<Vec3> x = x0;
  x[2] += Vec3{0.03, -0.02, 0.05};
  const std::vector<Vec3> f = pore_forces(pc, x);
  const double u = pc.part_pressure(0);
  Vec3 force_sum{}, torque{};
  double scale = 0.0;
  for (int k = 0; k < 4; ++k) {
    force_sum += f[k];
    torque += cross(x[k], f[k]);
    scale += norm(x[k]) * norm(f[k]);
  }
  // Zero to rounding: 1e-12 of sum |x| |F|.
  EXPECT_LT(norm(force_sum), 1e-12 * scale);
  EXPECT_LT(norm(torque), 1e-12 * scale);
  // sum_k x_k (outer) dV/dx_k = V I, with dV/dx_k = F_k / u; 1e-12 relative to V.
  const double v = det_volume(x[0], x[1], x[2], x[3]);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double m = 0.0;
      for (int k = 0; k < 4; ++k) m += x[k][i] * f[k][j] / u;
      EXPECT_NEAR(m, i == j ? v : 0.0, 1e-12 * v) << i << j;
    }
  }
}

TEST(PoreCell, CompressionRaisesPressureAndPushesNodesApart) {
  const std::vector<Vec3> x0 = reference_cell();
  PoreConstraint pc = one_cell(x0);
  const Vec3 centroid = 0.25 * (x0[0] + x0[1] + x0[2] + x0[3]);
  std::vector<Vec3> x = x0;
  for (Vec3& p : x) p = centroid + 0.99 * (p - centroid);
  const std::vector<Vec3> f = pore_forces(pc, x);
  // Uniform shrinking by 0.99: eps_v = 0.99^3 - 1 exactly, to 1e-12 relative.
  const double expected = -kKw * (0.99 * 0.99 * 0.99 - 1.0);
  EXPECT_GT(pc.part_pressure(0), 0.0);
  EXPECT_NEAR(pc.part_pressure(0), expected, 1e-12 * expected);
  for (int k = 0; k < 4; ++k) EXPECT_GT(dot(f[k], x[k] - centroid), 0.0) << "corner " << k;
  // Energy Kw (V - V0)^2 / (2 V0) = V0 u^2 / (2 Kw) for one part, 1e-10 relative.
  const double v0 = det_volume(x0[0], x0[1], x0[2], x0[3]);
  EXPECT_NEAR(pc.energy(), v0 * expected * expected / (2 * kKw), 1e-10 * pc.energy());
}

TEST(PoreCell, StiffnessOfOneFreeNodeIsKwNSquaredOver36V) {
  const std::vector<Vec3> x = reference_cell();
  PoreConstraint pc = one_cell(x);
  // Only node 0 moves (the others fixed: inverse mass 0): omega^2 = Kw |n_0|^2 / (36 V0 m_0), with
  // n_0 = 6 dV/dx_0, the face (1, 2, 3)'s twice-area normal. 1e-12 relative.
  const std::vector<double> inv_mass = {0.5, 0.0, 0.0, 0.0};
  const Vec3 n0 = cross(x[2] - x[1], x[3] - x[1]);
  const double v0 = det_volume(x[0], x[1], x[2], x[3]);
  // Guard: the Gram entry's algebra; the bound on the whole assembly is verified against a dense
  // eigen-solve of finite differences by StiffnessBoundCoversLargestEigenvalue.
  const double expected = kKw * norm2(n0) / (36.0 * v0) * inv_mass[0];
  EXPECT_NEAR(pc.max_stiffness_over_mass(x, inv_mass), expected, 1e-12 * expected);
}

}  // namespace
}  // namespace quicksand::pore
