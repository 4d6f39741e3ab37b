// Isotropic compression by six servo walls (docs/physics.md section 5, step 2) and the whole-sample
// Love-Weber stress against the wall stress (section 4).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "engine/core/measure.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

constexpr double kTarget = 5.0e3;  // Pa

// n grains with radii uniform in [0.45, 0.9] mm, placed at random without overlap in a cube of
// solid fraction `phi` (the larger ones first), at rest; the walls on the cube's faces.
void loose_cloud(Simulation& s, int n, double phi, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> radius(0.45e-3, 0.9e-3);
  std::vector<double> radii(n);
  double solid = 0.0;
  for (double& r : radii) {
    r = radius(rng);
    solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  std::sort(radii.begin(), radii.end(), std::greater<>());
  const double side = std::cbrt(solid / phi);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    const double r = radii[k];
    for (int attempt = 0;; ++attempt) {
      ASSERT_LT(attempt, 100000) << "cannot place grain " << k;
      const Vec3 x{r + (side - 2 * r) * unit(rng), r + (side - 2 * r) * unit(rng),
                   r + (side - 2 * r) * unit(rng)};
      bool free = true;
      for (std::size_t j = 0; j < s.grains.size() && free; ++j) {
        const double reach = r + s.grains.radius[j];
        free = norm2(x - s.grains.position[j]) > reach * reach;
      }
      if (free) {
        s.grains.add(k, x, r, test::kDensity);
        break;
      }
    }
  }
  s.box = Box::around({0.0, 0.0, 0.0}, {side, side, side});
}

double worst_wall_deviation(const std::array<double, Box::kWalls>& stress) {
  double worst = 0.0;
  for (double sigma : stress) worst = std::max(worst, std::abs(sigma / kTarget - 1.0));
  return worst;
}

std::array<double, Box::kWalls> wall_stresses(const Box& box) {
  std::array<double, Box::kWalls> out{};
  for (int w = 0; w < Box::kWalls; ++w) out[w] = box.stress(w);
  return out;
}

// 300 grains, Table I contacts with mu0 = 0 (frictionless: see the note below), e = 0.2, six servo
// walls at 5 kPa, dt = 0.3 dt_crit, servo gain 0.5 (docs/physics.md section 5) and speed cap
// 1e-4 r_min per step. Measured: rest after 3.3-3.9e5 steps (the count is chaotic: any change of
// rounding in the engine moves it), 10-15 s on one core of a loaded machine; 1.5e6 is the bound.
//
// Note: with mu0 = 0.2 the walls and the unbalanced force converge as fast, but the kinetic energy
// stays above the elastic energy (1.3x after 4e5 steps, decaying by ~2% per 5e4 steps), mostly the
// spin of rattlers and the ringing of sticking contacts: the law has no tangential or rotational
// damping, so only sliding removes that energy.
TEST(ServoStress, IsotropicCompressionReachesRestAtTarget) {
  const test::SingleThread serial;  // 300 grains: OpenMP costs more than it gains
  Simulation s;
  s.material = test::paper_material(/*mu=*/0.0, /*e=*/0.2);
  loose_cloud(s, 300, 0.3, 2018);
  const double r_min = test::min_radius(s.grains);
  s.dt = 0.3 * stable_step(s.grains, s.material).dt_crit;
  s.skin = 0.1 * r_min;
  s.box.servo.max_speed = 1e-4 * r_min / s.dt;
  for (Wall& w : s.box.walls) {
    w.control = WallControl::servo;
    w.target_stress = kTarget;
  }
  s.prepare();
  const double side0 = s.box.length(0);

  // Rest (docs/physics.md section 5): every wall within 1% of the target, kinetic energy below 1e-2
  // of the elastic energy, unbalanced force ratio below 1e-2; checked every 100 steps.
  constexpr std::int64_t kMaxSteps = 1500000;
  std::int64_t rest_at = -1;
  for (std::int64_t k = 1; k <= kMaxSteps && rest_at < 0; ++k) {
    s.advance();
    if (k % 100 != 0 || worst_wall_deviation(wall_stresses(s.box)) > 0.01) continue;
    const Energies e = energies(s);
    if (e.kinetic < 1e-2 * (e.contact + e.wall) && unbalanced_force_ratio(s) < 1e-2) rest_at = k;
  }
  ASSERT_GE(rest_at, 0) << "no rest within " << kMaxSteps << " steps";
  const double phi_ratio = std::pow(side0 / s.box.length(0), 3.0);  // solid fraction / 0.3

  // The servo holds the target: over 1e4 more steps every wall's stress, averaged over windows of
  // 100 steps (1/20 of the servo's response to a rattler), stays within 1%. Single steps may
  // exceed it briefly: a rattler striking a wall brings its dashpot force at once (seen up to 1.1%
  // with 200 grains; 0.17% here); they must stay within 3%.
  constexpr int kHold = 10000, kWindow = 100;
  double worst_window = 0.0, worst_step = 0.0;
  std::array<double, Box::kWalls> window{};
  for (int k = 1; k <= kHold; ++k) {
    s.advance();
    const auto now = wall_stresses(s.box);
    worst_step = std::max(worst_step, worst_wall_deviation(now));
    for (int w = 0; w < Box::kWalls; ++w) window[w] += now[w] / kWindow;
    if (k % kWindow == 0) {
      worst_window = std::max(worst_window, worst_wall_deviation(window));
      window = {};
    }
  }
  EXPECT_LT(worst_window, 0.01);
  EXPECT_LT(worst_step, 0.03);

  // At rest the whole-sample Love-Weber stress with the wall contacts equals the wall stress
  // (diagonal components, tolerance 1%); without them it is lower by about 2 R / L (~15% here,
  // a small sample): assert at least 2% lower.
  const Eigen::Matrix3d with = contact_stress(s, true), without = contact_stress(s, false);
  const Eigen::Matrix3d walls = wall_stress(s.box);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(with(a, a), walls(a, a), 1e-2 * walls(a, a)) << "axis " << a;
    EXPECT_LT(without(a, a), 0.98 * walls(a, a)) << "axis " << a;
    EXPECT_NEAR(walls(a, a), kTarget, 1e-2 * kTarget) << "axis " << a;
  }
  std::printf("rest after %lld steps (solid fraction 0.3 -> %.3f); then worst wall deviation %.2e "
              "(100-step means) %.2e (single steps)\n",
              static_cast<long long>(rest_at), 0.3 * phi_ratio, worst_window, worst_step);
  for (int a = 0; a < 3; ++a)
    std::printf("axis %d: walls %.1f Pa, contacts with walls %.1f Pa (%+.1e), without %.1f Pa (%+.1e)\n",
                a, walls(a, a), with(a, a), with(a, a) / walls(a, a) - 1.0, without(a, a),
                without(a, a) / walls(a, a) - 1.0);
}

}  // namespace
}  // namespace quicksand
