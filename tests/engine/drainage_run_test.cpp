// Drainage in runs (docs/physics.md section 3, "Drainage"): the undrained model's results kept to
// the bit, the water conserved, restarts bit-identical, a large conductivity giving the drained
// response, and the scene's keys.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/random.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"
#include "engine/scene/scene_setup.hpp"
#include "exception_message.hpp"

namespace quicksand {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("quicksand-drainage-test-" + name);
  fs::remove_all(p);
  return p;
}

// The dense 2000-grain 5 kPa packing in an oedometer (x, y and the bottom fixed), its top wall's
// target raised to 15 kPa from the first step, with pore water on the hull-only mesh at Nc = 33.
std::string column(const std::string& water, std::int64_t steps, double kw = 10e6) {
  std::ostringstream s;
  s << "[grains]\nfile = \"" << QUICKSAND_TEST_DATA << "/packing5k_2000.txt\"\n"
    << "[walls]\nall = { control = \"fixed\" }\nz_max = { control = \"servo\", stress = 15.0e3 }\n"
    << "[run]\nsteps = " << steps << "\ndamping = 2.0e4\n[output]\ninterval = 100\n"
    << "[pore_water]\nkw = " << kw << "\ncells_per_part = 33\nboundary_layer = false\n" << water;
  return s.str();
}

Simulation set_up_column(const std::string& text) {
  const Scene scene = parse_scene(text, "column.toml");
  Simulation s;
  Rng rng(scene.seed);
  set_up(scene, rng, s);
  return s;
}

double settlement(const Simulation& s) { return s.box.reference_length[2] - s.box.length(2); }

// The undrained model is unchanged by drainage's arrival: a conductivity of 0 (the default) runs
// the same code as before it, and its series is the one stored from the build before drainage
// existed (tests/data/undrained_series.csv, tiny_pore.toml's 200 steps), every column to the bit.
TEST(Drainage, UndrainedResultsAreTheStoredOnes) {
  const fs::path out = scratch("undrained");
  std::ifstream scene_file(std::string(QUICKSAND_TEST_DATA) + "/tiny_pore.toml");
  std::stringstream text;
  text << scene_file.rdbuf() << "\n";
  for (const std::string extra : {"", "hydraulic_conductivity = 0.0\n"}) {
    RunOptions o;
    o.out_dir = out;
    o.overwrite = true;
    std::ostringstream log;
    std::string scene_text = text.str();
    scene_text.insert(scene_text.find("cells_per_part = 33\n") + 20, extra);
    ASSERT_EQ(run_scene(parse_scene(scene_text, std::string(QUICKSAND_TEST_DATA) + "/tiny_pore.toml"), o, log).outcome,
              RunOutcome::completed);
    std::ifstream got(out / "series.csv"), want(std::string(QUICKSAND_TEST_DATA) + "/undrained_series.csv");
    std::stringstream a, b;
    a << got.rdbuf();
    b << want.rdbuf();
    ASSERT_FALSE(b.str().empty());
    EXPECT_EQ(a.str(), b.str()) << "with '" << extra << "'";
  }
}

// Stored water plus drained water is constant to round-off, step by step, while the loaded
// column drains through its top; the water that left is the pressure's fall over Kw, roughly.
TEST(Drainage, WaterIsConservedWhileTheColumnDrains) {
  Simulation s = set_up_column(column("hydraulic_conductivity = 1.0e-3\ndrained = [\"z_max\"]\n", 3000));
  const PoreMeasures start = pore_measures(s);
  ASSERT_GT(start.water, 0.0);
  EXPECT_EQ(start.drained, 0.0);
  double peak = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    s.advance();
    if (k % 100) continue;
    const PoreMeasures m = pore_measures(s);
    EXPECT_NEAR(m.water + m.drained, start.water, 1e-13 * start.water) << "step " << k;
    EXPECT_GE(m.drained, 0.0);
    peak = std::max(peak, m.u_b);
  }
  EXPECT_GT(peak, 10.0);  // the load raised the pressure before it drained
  EXPECT_GT(pore_measures(s).drained, 0.0);
  EXPECT_LT(pore_measures(s).u_b, 0.2 * peak);
}

// A large conductivity drains as fast as the load comes: the column settles as the dry one does
// (within 1% of its settlement, measured 0.7%; the undrained column settles 2.1% less) with no pressure left
// (u_b below 1% of the undrained run's). The servo rings for a few thousand steps after the load:
// the settlements are the means over the last 3000 of 8000 steps.
TEST(Drainage, LargeConductivityGivesTheDrainedResponse) {
  auto run = [](const std::string& water, double kw) {
    Simulation s = set_up_column(column(water, 8000, kw));
    double sum = 0.0;
    int n = 0;
    for (int k = 1; k <= 8000; ++k) {
      s.advance();
      if (k > 5000 && k % 50 == 0) {
        sum += settlement(s);
        ++n;
      }
    }
    return std::pair(sum / n, pore_measures(s).u_b);
  };
  const auto [dry, dry_u] = run("", 0.0);
  const auto [undrained, undrained_u] = run("", 10e6);
  const auto [drained, drained_u] = run("hydraulic_conductivity = 1.0\ndrained = [\"z_max\"]\n", 10e6);
  std::printf("settlement: dry %.6g, undrained %.6g, drained %.6g m; u_b: undrained %.4g, drained %.4g Pa\n", dry,
              undrained, drained, undrained_u, drained_u);
  EXPECT_EQ(dry_u, 0.0);
  EXPECT_GT(undrained_u, 100.0);
  EXPECT_LT(undrained, 0.985 * dry);
  EXPECT_NEAR(drained, dry, 1e-2 * dry);
  EXPECT_LT(std::abs(drained_u), 1e-2 * undrained_u);
}

// A checkpoint holds the flow network, the stored water and the drained total: a continuation is
// the uninterrupted run to the bit, and a scene asking for another conductivity is refused.
TEST(Drainage, RestartIsBitIdenticalAndKeepsTheNetwork) {
  const std::string water = "hydraulic_conductivity = 1.0e-3\ndrained = [\"z_max\"]\n";
  auto run = [](const std::string& text, const fs::path& out, std::optional<fs::path> restart) {
    RunOptions o;
    o.out_dir = out;
    o.restart = restart;
    std::ostringstream log;
    return run_scene(parse_scene(text, "column.toml"), o, log).outcome;
  };
  const fs::path straight = scratch("straight"), first = scratch("first"), second = scratch("second");
  ASSERT_EQ(run(column(water, 600), straight, {}), RunOutcome::completed);
  ASSERT_EQ(run(column(water, 300), first, {}), RunOutcome::completed);
  ASSERT_EQ(run(column(water, 300), second, first / "checkpoint.h5"), RunOutcome::completed);
  const SavedState a = read_checkpoint((straight / "checkpoint.h5").string());
  const SavedState b = read_checkpoint((second / "checkpoint.h5").string());
  EXPECT_EQ(a.grains.position, b.grains.position);
  ASSERT_TRUE(a.pore_water && b.pore_water);
  EXPECT_EQ(a.pore_water->water, b.pore_water->water);
  EXPECT_EQ(a.pore_water->drained, b.pore_water->drained);
  EXPECT_GT(a.pore_water->drained, 0.0);
  EXPECT_EQ(a.pore_water->network.pairs.size(), b.pore_water->network.pairs.size());
  EXPECT_FALSE(a.pore_water->network.outlets.empty());
  const std::string other = column("hydraulic_conductivity = 2.0e-3\ndrained = [\"z_max\"]\n", 300);
  EXPECT_THROW(run(other, scratch("other"), first / "checkpoint.h5"), SceneError);
}

TEST(Drainage, BadKeysAreNamed) {
  auto message = [](const std::string& water, const std::string& layer = "boundary_layer = false\n") {
    const std::string text = std::string("[grains]\ncount = 10\nradius = [0.45e-3, 0.9e-3]\nsolid_fraction = 0.3\n") +
                             "[run]\nsteps = 10\n[pore_water]\n" + layer + water;
    return test::message_of<SceneError>([&] { parse_scene(text, "bad.toml"); });
  };
  EXPECT_NE(message("hydraulic_conductivity = -1.0\n").find("key 'pore_water.hydraulic_conductivity': expected a hydraulic conductivity >= 0"),
            std::string::npos);
  EXPECT_NE(message("hydraulic_conductivity = 1e-3\ndrained = [\"top\"]\n").find("key 'pore_water.drained': expected an array of wall names"),
            std::string::npos);
  EXPECT_NE(message("drained = [\"z_max\"]\n").find("no drained walls while hydraulic_conductivity is 0"), std::string::npos);
  EXPECT_NE(message("hydraulic_conductivity = 1e-3\ndrained = [\"z_max\"]\n", "").find("boundary_layer = false beside it"),
            std::string::npos);
  EXPECT_NE(message("kw = 0.0\nhydraulic_conductivity = 1e-3\n").find("0 with kw = 0"), std::string::npos)
      << message("kw = 0.0\nhydraulic_conductivity = 1e-3\n");
}

}  // namespace
}  // namespace quicksand
