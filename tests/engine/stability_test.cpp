// The stability limit dt_crit (PHYSICS.md section 2): its value for the paper's grains, a run well
// below it that stays bounded, and one above it that blows up.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "engine/measure.hpp"
#include "engine/simulation.hpp"
#include "engine/stability.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

TEST(Stability, CriticalStepOfThePapersGrains) {
  // 1000 grains, R uniform in [0.45, 0.9] mm, rho 3000, kn = kt = 1e6 (Table I); positions do not
  // matter to the estimate. With and without rolling resistance (beta = 0.12 is not the stiffest).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> radius(0.45e-3, 0.9e-3);
  Grains g;
  for (int k = 0; k < 1000; ++k) g.add(k, {0.003 * k, 0.0, 0.0}, radius(rng), test::kDensity);
  g.add(1000, {-1.0, 0.0, 0.0}, 0.1e-3, test::kDensity, /*fixed=*/true);  // fixed: not counted
  double m_min = 1e300;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (!g.fixed(i)) m_min = std::min(m_min, 1.0 / g.inv_mass[i]);
  for (const double beta : {0.0, 0.12}) {
    const Material m = test::paper_material(0.2, 0.2, beta);
    const double ratio = stable_step(g, m).dt_crit / std::sqrt(m_min / m.kn);
    EXPECT_GT(ratio, 0.4);
    EXPECT_LT(ratio, 0.5);
    // The estimate of stability.hpp: 6 tangential springs through the lever R, 2 / sqrt(21).
    EXPECT_NEAR(ratio, 2.0 / std::sqrt(21.0), 1e-12);
    std::printf("beta %.2f: dt_crit = %.4f sqrt(m_min / kn) = %.4e s\n", beta, ratio,
                stable_step(g, m).dt_crit);
  }
}

struct Outcome {
  double max_overlap_ratio = 0.0;
  double energy_growth = 0.0;  // max E(t) / E(0)
  int steps_run = 0;
  bool blew_up = false;        // overlap ratio > 1e-2, energy x100, or NaN
};

// The dense packing (friction, damping, rolling on) with random velocities (kinetic energy about
// the stored elastic energy), at dt = fraction * dt_crit, for at most `steps` steps.
Outcome run_packing(double fraction, int steps) {
  const test::SingleThread serial;
  Simulation s;
  test::load_packing(s, test::paper_material(/*mu=*/0.2, /*e=*/0.2, /*beta=*/0.12), fraction);
  s.prepare();
  test::randomise_velocities(s.grains, 0.01, 0.01 / 0.6e-3, 31);
  s.refresh_forces();
  const double e0 = energies(s).total();
  Outcome o;
  for (int k = 0; k < steps && !o.blew_up; ++k) {
    const StepReport r = s.advance();
    o.steps_run = k + 1;
    const double ratio = r.contacts.max_overlap_ratio;
    o.max_overlap_ratio = std::max(o.max_overlap_ratio, ratio);
    const double e = energies(s).total();
    if (std::isfinite(e)) o.energy_growth = std::max(o.energy_growth, e / e0);
    o.blew_up = !(ratio <= 1e-2) || !(e <= 100.0 * e0);
  }
  return o;
}

TEST(Stability, BoundedBelowTheLimitBlowsUpAboveIt) {
  // 0.3 dt_crit: 2000 steps stay bounded, the overlaps stay small (5 kPa gives ~2e-5 R; the
  // random velocities add a little) and damping only takes energy away.
  const Outcome safe = run_packing(0.3, 2000);
  EXPECT_FALSE(safe.blew_up);
  EXPECT_EQ(safe.steps_run, 2000);
  EXPECT_LT(safe.max_overlap_ratio, 1e-2);
  EXPECT_LT(safe.energy_growth, 1.0 + 1e-3);
  // 3 dt_crit: it blows up within a few hundred steps.
  const Outcome unsafe = run_packing(3.0, 500);
  EXPECT_TRUE(unsafe.blew_up);
  std::printf("0.3 dt_crit: max overlap ratio %.2e, max E/E0 %.4f over %d steps; 3 dt_crit: blew up "
              "after %d steps (overlap ratio %.2e, E/E0 %.2e)\n",
              safe.max_overlap_ratio, safe.energy_growth, safe.steps_run, unsafe.steps_run,
              unsafe.max_overlap_ratio, unsafe.energy_growth);
}

}  // namespace
}  // namespace quicksand
