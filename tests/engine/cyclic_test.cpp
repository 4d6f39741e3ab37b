// Cyclic undrained loading ([shear] mode = "cyclic", docs/physics.md section 5): the axial walls
// follow the sine (strain control to round-off, stress control by the servo), the scene's keys are
// checked, the stop (p', the double amplitude, the cycles) is the one asked for, and a cyclic
// shear restarts bit for bit from its own checkpoint.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <unistd.h>

#include "engine/core/measure.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/series.hpp"
#include "engine/protocol/cyclic.hpp"
#include "engine/protocol/triaxial.hpp"
#include "engine_test_support.hpp"
#include "scene_error.hpp"

namespace quicksand {
namespace {

namespace fs = std::filesystem;

const std::string kCyclic = test::kTenGrainTriaxial + "mode = \"cyclic\"\ncsr = 0.1\nfrequency = 200.0\n";

std::string error_of(const std::string& text) { return test::scene_error(text); }

// Strain control sets a target length each step, so eps_z is the sine to 1e-12 over five cycles
// (a rate-based update would drift by about amplitude * (omega dt)^2 = 2e-9 a step here),
// both walls moving alike and eps_z positive (compression) in the first half-cycle. One grain in
// a 1 cm box: the walls never touch it.
TEST(Cyclic, StrainControlFollowsTheSine) {
  Simulation s = test::one_grain();
  s.prepare();
  for (int w : {kZMin, kZMax}) s.box.walls[w].control = WallControl::velocity;
  const double amplitude = 1e-3, frequency = 2000.0;
  s.box.cycle = AxialCycle{AxialCycle::Control::strain, 0.0, amplitude, frequency, s.step};
  s.box.follow_cycle(s.step, s.dt);
  double worst = 0.0, highest = 0.0;
  const auto steps = static_cast<std::int64_t>(5.0 / (frequency * s.dt));
  for (std::int64_t k = 1; k <= steps; ++k) {
    s.advance();
    const double expected = amplitude * std::sin(2.0 * std::numbers::pi * frequency * (static_cast<double>(k) * s.dt));
    worst = std::max(worst, std::abs(axial_strain(s.box) - expected));
    if (k < steps / 10) highest = std::max(highest, axial_strain(s.box));
    ASSERT_EQ(s.box.walls[kZMin].inward_speed, s.box.walls[kZMax].inward_speed) << k;
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(highest, amplitude, 1e-3 * amplitude);
}

// Stress control moves the axial servo walls' target: sigma_c + 2 CSR sigma_c sin(2 pi f t), from the
// stage's first step (not step 0 of the run).
TEST(Cyclic, StressControlMovesTheServoTarget) {
  Box box;
  for (int w : {kZMin, kZMax}) box.walls[w].control = WallControl::servo;
  // The stage starts at step 1100, a tenth of a cycle after step 0 (a quarter cycle is 250 steps).
  box.cycle = AxialCycle{AxialCycle::Control::stress, 5e3, 1e3, 100.0, 1100};
  const double dt = 1e-5;
  box.follow_cycle(1100, dt);
  EXPECT_EQ(box.walls[kZMax].target_stress, 5e3);
  box.follow_cycle(1350, dt);
  EXPECT_NEAR(box.walls[kZMax].target_stress, 6e3, 1e-9);
  EXPECT_EQ(box.walls[kZMin].target_stress, box.walls[kZMax].target_stress);
  box.follow_cycle(1850, dt);
  EXPECT_NEAR(box.walls[kZMin].target_stress, 4e3, 1e-9);
}

// The triaxial scene's cyclic shear: its walls, cycle and stop, and every wrong key named.
TEST(Cyclic, SceneIsChecked) {
  const StageScenes stress = stage_scenes(parse_scene(kCyclic, "c.toml"));
  for (int w : {kZMin, kZMax}) {
    EXPECT_EQ(stress.shear.walls[w].control, WallControl::servo);
    EXPECT_EQ(stress.shear.walls[w].stress, 5e3);
  }
  EXPECT_EQ(stress.shear.walls[kXMin].control, WallControl::servo);
  ASSERT_TRUE(stress.shear.cycle.has_value());
  EXPECT_EQ(stress.shear.cycle->amplitude, 1e3);  // q = 2 CSR sigma'_c
  EXPECT_EQ(stress.shear.cycle->mean, 5e3);
  EXPECT_EQ(stress.shear.cycle->frequency, 200.0);
  EXPECT_TRUE(stress.shear.until.is(StopCondition::Kind::liquefaction));
  EXPECT_EQ(stress.shear.until.p_eff_below, 0.05 * 5e3);
  EXPECT_EQ(stress.shear.until.double_amplitude, 0.05);
  EXPECT_EQ(stress.shear.until.cycles, 50.0);
  EXPECT_FALSE(stress.compression.cycle.has_value());

  std::string strain = kCyclic;
  strain.replace(strain.find("csr = 0.1"), 9, "control = \"strain\"\nstrain_amplitude = 2.0e-4\ncycles = 7\nliquefied_below = 0.1");
  const StageScenes strained = stage_scenes(parse_scene(strain, "c.toml"));
  EXPECT_EQ(strained.shear.walls[kZMax].control, WallControl::velocity);
  EXPECT_EQ(strained.shear.cycle->control, AxialCycle::Control::strain);
  EXPECT_EQ(strained.shear.cycle->amplitude, 2e-4);
  EXPECT_EQ(strained.shear.cycle->mean, 0.0);
  EXPECT_EQ(strained.shear.until.p_eff_below, 0.1 * 5e3);
  EXPECT_EQ(strained.shear.until.double_amplitude, 0.0);  // the strain's range is the one asked for
  EXPECT_EQ(strained.shear.until.cycles, 7.0);

  const std::pair<std::string, std::string> wrong[] = {
      {kCyclic + "axial_strain = 0.01\n", "key 'shear.axial_strain': expected no monotonic loading key"},
      {kCyclic + "inertial_number = 1e-3\n", "key 'shear.inertial_number': expected no monotonic loading key"},
      {strain + "csr = 0.1\n", "key 'shear.csr': expected 'strain_amplitude' with control = 'strain'"},
      {std::string(kCyclic).replace(kCyclic.find("csr = 0.1"), 9, "csr = 0.5"), "key 'shear.csr': expected a ratio in (0, 0.5)"},
      {std::string(kCyclic).replace(kCyclic.find("csr = 0.1"), 9, ""), "key 'shear.csr': expected the cyclic stress ratio"},
      {std::string(kCyclic).replace(kCyclic.find("frequency = 200.0"), 17, ""), "key 'shear.frequency': expected the cycle's frequency"},
      {std::string(kCyclic).replace(kCyclic.find("frequency = 200.0"), 17, "frequency = -1.0"), "key 'shear.frequency': expected a frequency > 0"},
      {kCyclic + "liquefied_below = 1.0\n", "key 'shear.liquefied_below': expected a fraction of sigma'_c in (0, 1)"},
      {kCyclic + "control = \"load\"\n", "key 'shear.control': expected one of 'strain', 'stress'"},
      {std::string(kCyclic).replace(kCyclic.find("mode = \"cyclic\""), 15, "mode = \"monotonic\""),
       "key 'shear.csr': expected mode = 'cyclic' for a cyclic key"},
  };
  for (const auto& [text, message] : wrong) EXPECT_NE(error_of(text).find(message), std::string::npos) << error_of(text);
}

// The watch's three ends, on a box without grains (p' = 0): by p' when it is below the limit; by
// the range of eps_z within one cycle (a new cycle starts its range afresh); by the cycles done.
TEST(Cyclic, WatchEndsByStressByRangeOrByCycles) {
  Simulation s;
  s.box = Box::around({0, 0, 0}, {0.01, 0.01, 0.01});
  s.dt = 1e-4;
  s.box.cycle = AxialCycle{AxialCycle::Control::stress, 5e3, 1e3, 10.0, 0};  // 1000 steps a cycle
  StopCondition stop{StopCondition::Kind::liquefaction};
  stop.p_eff_below = 1.0;
  stop.double_amplitude = 0.05;
  stop.cycles = 3.0;
  const std::optional<CycleEnd> by_stress = CycleWatch(stop, {}).check(s);
  ASSERT_TRUE(by_stress.has_value());
  EXPECT_TRUE(by_stress->liquefied);
  EXPECT_NE(by_stress->message.find("p' = 0 Pa, below 1 Pa"), std::string::npos) << by_stress->message;

  stop.p_eff_below = -1.0;  // never
  CycleWatch watch(stop, {});
  auto place = [&](std::int64_t step, double eps_z) {
    s.step = step;
    s.box.walls[kZMax].position = 0.01 * (1.0 - eps_z);
  };
  auto at = [&](std::int64_t step, double eps_z) {
    place(step, eps_z);
    return watch.check(s);
  };
  EXPECT_FALSE(at(100, 0.03));
  EXPECT_FALSE(at(900, -0.019));  // a range of 0.049
  EXPECT_FALSE(at(1100, -0.03));  // the next cycle: a range of 0 again
  EXPECT_EQ(watch.progress().cycle, 1);
  const std::optional<CycleEnd> by_range = at(1500, 0.021);
  ASSERT_TRUE(by_range.has_value());
  EXPECT_TRUE(by_range->liquefied);
  EXPECT_NE(by_range->message.find("in cycle 2 (after 1.5 cycles): eps_z ranged over 0.051"), std::string::npos)
      << by_range->message;
  EXPECT_EQ(watch.describe(s)["criterion"], "double_amplitude");
  EXPECT_EQ(watch.describe(s)["cycles_to_liquefaction"], 1.5);

  // The last cycle's range is reported at the first check of the next one.
  CycleWatch calm(stop, {});
  place(2100, 0.001);
  EXPECT_FALSE(calm.check(s));
  place(2900, -0.001);
  EXPECT_FALSE(calm.check(s));
  place(3000, 0.0);
  const std::optional<CycleEnd> by_cycles = calm.check(s);
  ASSERT_TRUE(by_cycles.has_value());
  EXPECT_FALSE(by_cycles->liquefied);
  EXPECT_NE(by_cycles->message.find("completed 3 cycles without liquefying (p' = 0 Pa; eps_z ranged over 0.002 in the last)"),
            std::string::npos) << by_cycles->message;
  EXPECT_TRUE(calm.describe(s)["cycles_to_liquefaction"].is_null());
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("quicksand-cyclic-" + name);
  fs::remove_all(p);
  return p;
}

RunResult shear(const std::string& text, const fs::path& out, const fs::path& sample,
                std::optional<fs::path> restart = {}) {
  const Scene scene = parse_scene(text, out.string() + ".toml");
  RunOptions o;
  o.out_dir = out;
  o.restart = restart;
  o.overwrite = !restart;
  std::ostringstream log;
  return run_triaxial(scene, o, restart ? std::nullopt : std::optional<fs::path>(sample), log);
}

// The tiny loose sample of tests/data (300 grains, mu0 = 0.2, wet), compressed once for the suite.
class CyclicShear : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // ctest runs each test in a process of its own, at once: one sample directory each.
    sample_ = new fs::path(scratch("sample-" + std::to_string(getpid())));
    std::ifstream in(std::string(QUICKSAND_TEST_DATA) + "/tiny_triaxial.toml");
    std::stringstream text;
    text << in.rdbuf();
    base_ = new std::string(text.str());
    RunOptions o;
    o.out_dir = *sample_;
    std::ostringstream log;
    // The compression alone: a shear of one step, kept apart from the cyclic runs.
    const RunResult r = run_triaxial(parse_scene(scene("mode = \"monotonic\"\naxial_strain = 0.002\nsteps = 1"), "s.toml"), o, {}, log);
    ASSERT_NE(r.outcome, RunOutcome::not_at_rest) << r.message;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*sample_);
    delete sample_;
    delete base_;
  }
  // tiny_triaxial.toml with its [shear] replaced.
  static std::string scene(const std::string& shear_keys) {
    std::string text = *base_;
    const auto begin = text.find("[shear]"), end = text.find("[pore_water]");
    return text.replace(begin, end - begin, "[shear]\n" + shear_keys + "\n\n");
  }
  static fs::path* sample_;
  static std::string* base_;
};
fs::path* CyclicShear::sample_ = nullptr;
std::string* CyclicShear::base_ = nullptr;

// A stress-controlled cycle at CSR 0.05 (q's amplitude 500 Pa): the walls' q follows the sine
// within 20% of its amplitude over the first half-cycle (the servo lags its moving target), the
// water's pressure rises and p' falls until the loose sample liquefies within its first cycles;
// the series counts the cycles and run.json says when and by what it liquefied.
TEST_F(CyclicShear, LooseSampleLiquefiesUnderStressControl) {
  const test::SingleThread serial;
  const fs::path out = scratch("stress");
  const RunResult r = shear(scene("mode = \"cyclic\"\ncsr = 0.05\nfrequency = 500.0\ncycles = 5"), out, *sample_);
  ASSERT_EQ(r.outcome, RunOutcome::liquefied) << r.message;
  const std::vector<SeriesRow> rows = read_series_csv(out / "series.csv");
  const auto column = [](const char* name) {
    for (std::size_t k = 0; k < kSeriesColumns.size(); ++k)
      if (std::string(kSeriesColumns[k].name) == name) return k;
    return kSeriesColumns.size();
  };
  const std::size_t cycle = column("cycle"), time = column("time"), p_eff = column("p_eff"), u_b = column("u_b");
  const std::size_t sz = column("sigma_z_max"), sx = column("sigma_x_max");
  const double t0 = rows.front()[time], amplitude = 500.0;
  double worst = 0.0;
  for (const SeriesRow& row : rows) {
    const double n = 500.0 * (row[time] - t0);
    EXPECT_NEAR(row[cycle], n, 1e-9) << row[time];
    if (n > 0.05 && n < 0.5)
      worst = std::max(worst, std::abs(row[sz] - row[sx] - amplitude * std::sin(2.0 * std::numbers::pi * n)));
  }
  EXPECT_LT(worst, 0.2 * amplitude);
  EXPECT_GT(rows.back()[u_b], 0.8 * 5e3);
  EXPECT_LT(rows.back()[p_eff], 0.05 * 5e3);
  const nlohmann::json info = nlohmann::json::parse(std::ifstream(out / "run.json"));
  EXPECT_EQ(info["outcome"]["status"], "liquefied");
  EXPECT_EQ(info["cyclic"]["criterion"], "p_eff");
  EXPECT_GT(info["cyclic"]["cycles_to_liquefaction"].get<double>(), 0.25);
  EXPECT_EQ(info["triaxial"]["mode"], "cyclic");
  EXPECT_EQ(info["triaxial"]["cyclic"]["csr"], 0.05);
}

// A strain-controlled cycle stopped by a step limit and continued from its own checkpoint
// liquefies at the same step, in the same state, bit for bit, as the run that went straight
// through: the phase counts from the stage's first step and the watch's range is in the checkpoint.
TEST_F(CyclicShear, StrainControlRestartsBitIdentically) {
  const test::SingleThread serial;
  const std::string keys = "mode = \"cyclic\"\ncontrol = \"strain\"\nstrain_amplitude = 5.0e-5\nfrequency = 2000.0\n";
  const fs::path straight = scratch("straight"), split = scratch("split");
  const RunResult whole = shear(scene(keys), straight, *sample_);
  ASSERT_EQ(whole.outcome, RunOutcome::liquefied) << whole.message;
  // Split after the second cycle's peak of eps_z (1.25 cycles), so that a continuation that lost the
  // range's part before the checkpoint would end with another one.
  const double cycles = nlohmann::json::parse(std::ifstream(straight / "run.json"))["cyclic"]["cycles"].get<double>();
  ASSERT_GT(cycles, 1.35) << whole.message;
  const auto at = static_cast<std::int64_t>(1.3 * static_cast<double>(whole.steps) / cycles);
  ASSERT_EQ(shear(scene(keys + "steps = " + std::to_string(at)), split, *sample_).outcome, RunOutcome::completed);
  EXPECT_GE(read_checkpoint((split / "checkpoint.h5").string()).cycle.cycle, 0);
  const RunResult continued = shear(scene(keys), split, *sample_, split / "checkpoint.h5");
  ASSERT_EQ(continued.outcome, RunOutcome::liquefied) << continued.message;
  EXPECT_EQ(continued.steps, whole.steps);
  EXPECT_EQ(continued.message, whole.message);
  const SavedState a = read_checkpoint((straight / "checkpoint.h5").string());
  const SavedState b = read_checkpoint((split / "checkpoint.h5").string());
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.grains.position, b.grains.position);
  EXPECT_EQ(a.grains.velocity, b.grains.velocity);
  for (int w = 0; w < kWalls; ++w) EXPECT_EQ(a.box.walls[w].position, b.box.walls[w].position) << w;
  EXPECT_EQ(a.cycle.cycle, b.cycle.cycle);
  EXPECT_EQ(a.cycle.strain_low, b.cycle.strain_low);
  EXPECT_EQ(a.cycle.strain_high, b.cycle.strain_high);
  EXPECT_EQ(read_series_csv(straight / "series.csv"), read_series_csv(split / "series.csv"));
}

}  // namespace
}  // namespace quicksand
