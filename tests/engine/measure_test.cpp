// Measurements on hand-built assemblies (docs/physics.md section 4): the Christoffersen stress of a
// sub-volume (box, sphere) from the contacts whose contact point it holds, the boundary's stress
// from the wall contacts, the homogeneity measure on a known field, contact counts, and the
// coordination numbers with and without rattlers.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "engine/core/measure.hpp"

namespace quicksand {
namespace {

constexpr double kR = 1e-3, kDelta = 1e-6, kKn = 1e6;

// Grains at rest (so the springs are empty and f = kn delta n) in a box far from them unless
// `walls` puts the box's x walls to touch the first and last grain by kDelta.
Simulation assembly(const std::vector<std::pair<Vec3, double>>& grains, bool walls = false) {
  Simulation s;
  s.material = {kKn, kKn, 0.5, 0.5, 0.0, 1.0};
  for (std::size_t k = 0; k < grains.size(); ++k)
    s.grains.add(static_cast<std::int64_t>(k), grains[k].first, grains[k].second, 3000.0);
  s.box = Box::around({-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  if (walls) {
    s.box.walls[kXMin].position = grains.front().first.x - grains.front().second + kDelta;
    s.box.walls[kXMax].position = grains[2].first.x + grains[2].second - kDelta;
  }
  s.dt = 1e-8;
  s.skin = 1e-5;
  s.prepare(false);
  return s;
}

// Two grains of radii ri, rj overlapping by kDelta along x, i at the origin.
Simulation pair(double ri, double rj) {
  return assembly({{{0, 0, 0}, ri}, {{ri + rj - kDelta, 0, 0}, rj}});
}

TEST(Measure, RegionVolumes) {
  EXPECT_DOUBLE_EQ(Region::box({0, 0, 0}, {1, 2, 3}).volume(), 6.0);
  EXPECT_DOUBLE_EQ(Region::sphere({1, 1, 1}, 2.0).volume(), 32.0 / 3.0 * std::numbers::pi);
  EXPECT_TRUE(Region::sphere({1, 1, 1}, 2.0).contains({2, 2, 2}));
  EXPECT_FALSE(Region::sphere({1, 1, 1}, 1.0).contains({2, 2, 2}));
}

TEST(Measure, SubVolumeStressOfOneContact) {
  const Simulation s = pair(kR, kR);
  const double d = 2 * kR - kDelta;
  // Equal radii: the contact point is half way, at x = d / 2. The force j receives is kn delta
  // along +x and the branch is d along +x: only sigma_xx = kn delta d / V. Tolerance 1e-9
  // relative: the overlap, recomputed from positions of ~1e-3 m, keeps about 13 digits of 1e-6.
  const Region box = Region::box({0, -kR, -kR}, {d, kR, kR});
  const Eigen::Matrix3d sigma = contact_stress(s, box);
  const double expected_box = kKn * kDelta * d / box.volume();
  EXPECT_NEAR(sigma(0, 0), expected_box, 1e-9 * expected_box);
  EXPECT_EQ(sigma(1, 1), 0.0);
  EXPECT_EQ(sigma(0, 1), 0.0);
  const Region sphere = Region::sphere({d / 2, 0, 0}, 0.5 * kR);
  const double expected_sphere = kKn * kDelta * d / sphere.volume();
  EXPECT_NEAR(contact_stress(s, sphere)(0, 0), expected_sphere, 1e-9 * expected_sphere);
  // A region beside the contact point holds nothing.
  EXPECT_EQ(contact_stress(s, Region::box({d / 2 + 1e-7, -kR, -kR}, {d, kR, kR}))(0, 0), 0.0);
}

TEST(Measure, ContactPointLiesOnTheIntersectionPlane) {
  // Unequal radii (1 and 0.5 mm, d = 1.499 mm): the radical plane, where |x - x_i|^2 - r_i^2 =
  // |x - x_j|^2 - r_j^2, lies 0.99966677785 mm from x_i (worked out by hand), not half way.
  const double ri = kR, rj = 0.5 * kR;
  const double a = 0.99966677785190e-3;
  const Simulation s = pair(ri, rj);
  const double eps = 1e-9;
  EXPECT_GT(contact_stress(s, Region::box({a - eps, -kR, -kR}, {a + eps, kR, kR}))(0, 0), 0.0);
  EXPECT_EQ(contact_stress(s, Region::box({a + eps, -kR, -kR}, {a + 3 * eps, kR, kR}))(0, 0), 0.0);
  EXPECT_EQ(contact_stress(s, Region::box({a - 3 * eps, -kR, -kR}, {a - eps, kR, kR}))(0, 0), 0.0);
}

// Guard: both sides are the same contact sum (the region's test only). The stress itself: the hand
// values of SubVolumeStressOfOneContact and BoundaryStressOfAGrainBetweenTwoWalls.
TEST(Measure, WholeBoxRegionEqualsTheSampleStressWithoutWalls) {
  const Simulation s = assembly({{{0, 0, 0}, kR}, {{2 * kR - kDelta, 0, 0}, kR},
                                 {{kR, 1.7 * kR, 0}, kR}, {{kR, 0.8 * kR, 1.6 * kR}, kR}});
  const Eigen::Matrix3d whole = contact_stress(s, false);
  const Eigen::Matrix3d region = contact_stress(s, Region::box(s.box.bounds().lo, s.box.bounds().hi));
  ASSERT_GT(whole.norm(), 0.0);
  EXPECT_LT((whole - region).norm(), 1e-12 * whole.norm());
}

// One grain squeezed between the x walls, off the box's centre in y and z: both sides of the
// average-stress theorem give sigma_xx = 2 kn delta (R - delta) / V and nothing else (the two wall
// forces are equal and opposite, so their first moments in y and z cancel).
TEST(Measure, BoundaryStressOfAGrainBetweenTwoWalls) {
  Simulation s = assembly({{{0.0, 0.003, -0.002}, kR}});
  s.box.walls[kXMin].position = -kR + kDelta;
  s.box.walls[kXMax].position = kR - kDelta;
  const double expected = 2.0 * kKn * kDelta * (kR - kDelta) / s.box.volume();
  const Eigen::Matrix3d boundary = boundary_stress(s), contacts = contact_stress(s, true);
  EXPECT_NEAR(boundary(0, 0), expected, 1e-9 * expected);
  EXPECT_NEAR(contacts(0, 0), expected, 1e-9 * expected);
  EXPECT_LT((boundary - contacts).norm(), 1e-9 * expected);
}

// A wall loaded off its centre: one grain pressing on x_max by delta, 3 mm above the box's centre
// in y. About the centre, -(x_c - c) (outer) F with F = -kn delta e_x at x_c = (x_max, 3 mm, 0):
// sigma_xx = kn delta L_x / (2 V) and, symmetrised, sigma_xy = kn delta (3 mm) / (2 V). The
// walls' diagonal stress has no xy part: it counts only the wall's total force.
TEST(Measure, BoundaryStressSeesWhereAWallIsLoaded) {
  const double y = 0.003;
  Simulation s = assembly({{{0.0, y, 0.0}, kR}});
  s.box.walls[kXMax].position = kR - kDelta;
  const double V = s.box.volume(), f = kKn * kDelta;
  const Eigen::Matrix3d boundary = boundary_stress(s);
  const double xx = f * 0.5 * s.box.length(0) / V, xy = 0.5 * f * y / V;
  EXPECT_NEAR(boundary(0, 0), xx, 1e-9 * xx);
  EXPECT_NEAR(boundary(0, 1), xy, 1e-9 * xy);
  EXPECT_NEAR(boundary(1, 0), xy, 1e-9 * xy);
  EXPECT_EQ(boundary(1, 1), 0.0);
  EXPECT_EQ(wall_stress(s.box)(0, 1), 0.0);
}

// The homogeneity measure on a known field. A 31 mm box: the windows tile [2, 29] mm (inset one
// largest diameter, 2 mm), 9 mm each, centred at 6.5, 15.5 and 24.5 mm; the central cube (half the
// side) spans [7.75, 23.25] mm. Each window holds one pair of grains touching along x at its
// centre, overlap delta_k: its p' = kn delta_k d_k / (3 V_w) (sigma_xx alone), the central cube's
// that of the middle pair over its own volume, the whole sample's every pair over the box's. One
// more pair near a wall counts for the whole sample and in no window: the band's alone.
TEST(Measure, HomogeneityOfAKnownField) {
  constexpr double L = 0.031, w = 0.009;
  const double centres[3] = {0.0065, 0.0155, 0.0245};
  std::vector<std::pair<Vec3, double>> grains;
  std::array<double, 27> delta{};
  for (int k = 0; k < 27; ++k) {
    delta[k] = kDelta * (1.0 + 0.1 * (k % 5));
    const Vec3 c{centres[k % 3], centres[(k / 3) % 3], centres[k / 9]};
    const double half = kR - 0.5 * delta[k];
    grains.push_back({c - Vec3{half, 0, 0}, kR});
    grains.push_back({c + Vec3{half, 0, 0}, kR});
  }
  const Vec3 near_wall{0.0013, 0.0155, 0.0155};  // contact point 1.3 mm from x_min, inside no window
  grains.push_back({near_wall - Vec3{0, kR - 0.5 * kDelta, 0}, kR});
  grains.push_back({near_wall + Vec3{0, kR - 0.5 * kDelta, 0}, kR});
  Simulation s = assembly(grains);
  s.box = Box::around({0, 0, 0}, {L, L, L});
  s.relist();

  auto pressure = [&](double overlap, double volume) { return kKn * overlap * (2 * kR - overlap) / (3 * volume); };
  double whole = pressure(kDelta, L * L * L);
  for (double d : delta) whole += pressure(d, L * L * L);
  const Homogeneity h = homogeneity(s);
  // Tolerance 1e-8 relative: overlaps of 1e-6 m recomputed from positions of ~1e-2 m.
  EXPECT_NEAR(h.whole, whole, 1e-8 * whole);
  const double centre = pressure(delta[13], std::pow(L / 2, 3));
  EXPECT_NEAR(h.centre, centre, 1e-8 * centre);
  EXPECT_NEAR(h.centre_ratio(), centre / whole, 1e-8);
  double mean = 0.0;
  for (int k = 0; k < 27; ++k) {
    const double expected = pressure(delta[k], w * w * w);
    EXPECT_NEAR(h.windows[k], expected, 1e-8 * expected) << "window " << k;
    mean += expected / 27;
  }
  double var = 0.0;
  for (int k = 0; k < 27; ++k) var += std::pow(pressure(delta[k], w * w * w) - mean, 2) / 27;
  EXPECT_NEAR(h.window_spread(), std::sqrt(var) / mean, 1e-8);
  EXPECT_NEAR(h.window_min(), pressure(delta[0], w * w * w), 1e-8 * mean);
  EXPECT_NEAR(h.window_max(), pressure(delta[4], w * w * w), 1e-8 * mean);
  // The band outside the windows holds the pair near the wall alone.
  const double band = pressure(kDelta, L * L * L - 27 * w * w * w);
  EXPECT_NEAR(h.band, band, 1e-7 * band);
  EXPECT_NEAR(h.band_ratio(), band / whole, 1e-7);
}

TEST(Measure, CoordinationWithAndWithoutRattlers) {
  // A chain of three touching grains and one far away.
  const std::vector<std::pair<Vec3, double>> grains = {{{0, 0, 0}, kR},
                                                       {{2 * kR - kDelta, 0, 0}, kR},
                                                       {{4 * kR - 2 * kDelta, 0, 0}, kR},
                                                       {{2 * kR, 5 * kR, 0}, kR}};
  const Simulation loose = assembly(grains);
  const ContactCounts n = contact_counts(loose);
  EXPECT_EQ(n.grains, (std::vector<int>{1, 2, 1, 0}));
  EXPECT_EQ(n.walls, (std::vector<int>{0, 0, 0, 0}));
  Coordination c = coordination(loose);
  EXPECT_DOUBLE_EQ(c.cn, 1.0);  // 2 x 2 contacts / 4 grains
  EXPECT_EQ(c.rattlers, 3u);    // both ends (one contact) and the lone grain
  EXPECT_DOUBLE_EQ(c.cn_mech, 0.0);
  // With the x walls pressing the chain's ends, the ends have two contacts each: only the lone
  // grain rattles, and the chain's two contacts count among three grains.
  const Simulation walled = assembly(grains, true);
  EXPECT_EQ(contact_counts(walled).walls, (std::vector<int>{1, 0, 1, 0}));
  c = coordination(walled);
  EXPECT_DOUBLE_EQ(c.cn, 1.0);
  EXPECT_EQ(c.rattlers, 1u);
  EXPECT_DOUBLE_EQ(c.cn_mech, 4.0 / 3.0);
}

}  // namespace
}  // namespace quicksand
