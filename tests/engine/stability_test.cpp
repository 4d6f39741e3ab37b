// The stability limit dt_crit (docs/physics.md section 2): its value for the paper's grains, a run well
// below it that stays bounded, and one above it that blows up; through the run loop, dry and with
// pore water, the estimate is safe and within 3x of the real limit, and the guard catches a run
// beyond it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>

#include "engine/io/checkpoint.hpp"
#include "engine/core/measure.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"
#include "engine_test_support.hpp"
#include "stability_scene.hpp"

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
    // Guard: the estimate of stability.hpp worked out by hand, 6 tangential springs through the
    // lever R, 2 / sqrt(21). Verified by EstimateIsSafeAndWithinThreeTimesOfTheRealLimit (runs).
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

RunResult run_case(const test::StabilityCase& c, double fraction, std::int64_t steps,
                   const std::filesystem::path& dir) {
  RunOptions o;
  o.out_dir = dir;
  o.overwrite = true;
  std::ostringstream log;
  const std::string packing = std::string(QUICKSAND_TEST_DATA) + "/packing5k_2000.txt";
  return run_scene(parse_scene(test::stability_scene(packing, c, fraction, steps), "stability.toml"),
                   o, log);
}

// The dense packing at rest in fixed walls, through the run loop and its guard, dry and with pore
// water (Kw = 10, 100 MPa; Nc = 33, 3). At dt_crit (which includes the pore stiffness) 2000 steps
// complete; at 3 dt_crit the guard fires within the first check (100 steps), so the real limit
// lies below 3 dt_crit. bench/stability_sweep.cpp bisects the real limit with 3000-step runs:
// 2.55 dt_crit dry, 1.81 and 1.23 at Nc = 33 (Kw = 10, 100 MPa), 1.30 and 1.27 at Nc = 3
// (docs/stability.md). Beyond it the run stops with blew_up, says why and where the last good
// state is, and that state (the last check before the blow-up) is on disk and finite.
TEST(Stability, EstimateIsSafeAndWithinThreeTimesOfTheRealLimit) {
  const test::SingleThread serial;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "quicksand-test-limit";
  for (const test::StabilityCase& c : test::kStabilityCases) {
    SCOPED_TRACE(c.name);
    const RunResult safe = run_case(c, 1.0, 2000, dir);
    EXPECT_EQ(safe.outcome, RunOutcome::completed) << safe.message;
    const RunResult beyond = run_case(c, 3.0, 2000, dir);
    ASSERT_EQ(beyond.outcome, RunOutcome::blew_up) << beyond.message;
    EXPECT_LE(beyond.steps, 100);
    EXPECT_NE(beyond.message.find("blew up at step"), std::string::npos) << beyond.message;
    EXPECT_NE(beyond.message.find("last good state (step 0)"), std::string::npos) << beyond.message;
    const SavedState good = read_checkpoint((dir / "checkpoint.h5").string());
    EXPECT_EQ(good.step, 0);
    EXPECT_EQ(good.pore_water.has_value(), c.kw >= 0.0);
    for (const Vec3& x : good.grains.position) ASSERT_TRUE(std::isfinite(norm2(x)));
    std::printf("%-14s 1.0 dt_crit: %s; 3.0 dt_crit: %s\n", c.name, safe.message.c_str(),
                beyond.message.substr(0, beyond.message.find(". The last")).c_str());
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace quicksand
