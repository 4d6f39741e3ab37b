// The run loop's snapshot hook (RunOptions::snapshot_hook): which states it receives. At the start
// of a fresh run, every snapshot_interval steps, and once at the end (the last good state after a
// blow-up, the stopping state on interrupt), never twice for one step.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/io/checkpoint.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"
#include "engine/protocol/triaxial.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("quicksand-hook-" + name);
  fs::remove_all(p);
  return p;
}

std::string scene_text(const std::string& run, const std::string& output, bool pore_water = false) {
  return std::string("[grains]\nfile = \"") + QUICKSAND_TEST_DATA + "/packing5k_2000.txt\"\n" +
         "[walls]\nall = { control = \"servo\", stress = 8.0e3 }\n[run]\n" + run + "\n[output]\n" +
         output + "\n[limits]\ncheck_interval = 10\n" +
         (pore_water ? "[pore_water]\ncells_per_part = 33\n" : "");
}

struct Seen {
  std::vector<std::int64_t> steps;
  std::vector<bool> with_pores;
};

RunResult run(const std::string& text, const fs::path& out, Seen& seen,
              std::optional<fs::path> restart = {}, const std::atomic<bool>* stop = nullptr) {
  const test::SingleThread serial;
  RunOptions o;
  o.out_dir = out;
  o.restart = restart;
  o.stop = stop;
  o.outputs.snapshot = [&](const Simulation& s, const SnapshotPiece&) {
    seen.steps.push_back(s.step);
    seen.with_pores.push_back(find_pore_water(s) != nullptr);
    EXPECT_GT(s.box.reference_volume(), 0.0);
  };
  std::ostringstream log;
  return run_scene(parse_scene(text, out.string() + ".toml"), o, log);
}

TEST(SnapshotHook, StartIntervalsAndEndOnce) {
  Seen a, b, c;
  run(scene_text("steps = 250", "snapshot_interval = 100"), scratch("a"), a);
  EXPECT_EQ(a.steps, (std::vector<std::int64_t>{0, 100, 200, 250}));
  run(scene_text("steps = 200", "snapshot_interval = 100"), scratch("b"), b);
  EXPECT_EQ(b.steps, (std::vector<std::int64_t>{0, 100, 200}));  // the end is step 200 itself
  run(scene_text("steps = 50", ""), scratch("c"), c);
  EXPECT_EQ(c.steps, (std::vector<std::int64_t>{50}));  // 0: only at the end
}

TEST(SnapshotHook, RestartContinuesWithoutRepeatingItsStart) {
  Seen first, second;
  const fs::path out = scratch("restart");
  run(scene_text("steps = 100", "snapshot_interval = 60"), out, first);
  EXPECT_EQ(first.steps, (std::vector<std::int64_t>{0, 60, 100}));
  // The stage's steps count from its start (200 in all); the multiples of the interval stay the same.
  run(scene_text("steps = 200", "snapshot_interval = 60"), out, second, out / "checkpoint.h5");
  EXPECT_EQ(second.steps, (std::vector<std::int64_t>{120, 180, 200}));
}

TEST(SnapshotHook, BlowUpGivesTheLastGoodStateWithItsPoreWater) {
  // dt about 10 dt_crit: the packing explodes within a few steps (as in run_test).
  Seen seen;
  const fs::path out = scratch("blowup");
  const RunResult r = run(scene_text("steps = 2000\ndt = 5e-6\nstability_study = true", "", true),
                          out, seen);
  ASSERT_EQ(r.outcome, RunOutcome::blew_up);
  ASSERT_EQ(seen.steps.size(), 1u);
  EXPECT_EQ(seen.steps[0], read_checkpoint((out / "checkpoint.h5").string()).step);
  EXPECT_LT(seen.steps[0], r.steps);
  EXPECT_TRUE(seen.with_pores[0]);
}

TEST(SnapshotHook, InterruptGivesTheStoppingState) {
  const std::atomic<bool> stop{true};
  Seen seen;
  const RunResult r = run(scene_text("steps = 1000", ""), scratch("interrupt"), seen, {}, &stop);
  EXPECT_EQ(r.outcome, RunOutcome::interrupted);
  EXPECT_EQ(seen.steps, (std::vector<std::int64_t>{1}));
}

TEST(SnapshotHook, AFailingSnapshotStopsTheRunAndLosesNothing) {
  // The hook throws at step 200 (as the VTK writer does on a full disk): the run stops there with
  // its checkpoint, series row and run.json, and says which snapshot failed and why.
  const test::SingleThread serial;
  const fs::path out = scratch("fails");
  RunOptions o;
  o.out_dir = out;
  std::vector<std::int64_t> seen;
  o.outputs.snapshot = [&](const Simulation& s, const SnapshotPiece&) {
    seen.push_back(s.step);
    if (s.step == 200) throw std::runtime_error("disk full (test)");
  };
  std::ostringstream log;
  const RunResult r = run_scene(
      parse_scene(scene_text("steps = 500", "snapshot_interval = 100\ninterval = 50"), "f.toml"), o, log);
  EXPECT_EQ(r.outcome, RunOutcome::output_failed);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{0, 100, 200}));  // none after the failure
  EXPECT_NE(r.message.find("snapshot of step 200 could not be written (disk full (test))"),
            std::string::npos) << r.message;
  EXPECT_NE(r.message.find("--restart"), std::string::npos) << r.message;
  EXPECT_EQ(read_checkpoint((out / "checkpoint.h5").string()).step, 200);
  std::ifstream info(out / "run.json");
  EXPECT_EQ(nlohmann::json::parse(info)["outcome"]["status"], "output_failed");
  std::ifstream series(out / "series.csv");
  std::string line, last;
  while (std::getline(series, line)) last = line;
  EXPECT_EQ(last.substr(0, last.find(',')), "200");  // the column `step`
}

TEST(SnapshotHook, TriaxialStagesHaveTheirOwnHooks) {
  // The compression stage's states go to compression_snapshot_hook (DIR/compression), the
  // shear's to snapshot_hook (DIR): the compressed sample's end and the shear's end.
  const test::SingleThread serial;
  const fs::path out = scratch("triaxial");
  RunOptions o;
  o.out_dir = out;
  std::vector<std::int64_t> compression, shear;
  o.compression_outputs.snapshot = [&](const Simulation& s, const SnapshotPiece&) { compression.push_back(s.step); };
  o.outputs.snapshot = [&](const Simulation& s, const SnapshotPiece&) { shear.push_back(s.step); };
  std::ostringstream log;
  const RunResult r =
      run_triaxial(load_scene(std::string(QUICKSAND_TEST_DATA) + "/tiny_triaxial.toml"), o, {}, log);
  ASSERT_EQ(r.outcome, RunOutcome::axial_strain) << r.message;
  const std::int64_t compressed = read_checkpoint((out / "compression" / "checkpoint.h5").string()).step;
  EXPECT_EQ(compression, (std::vector<std::int64_t>{compressed}));
  EXPECT_EQ(shear, (std::vector<std::int64_t>{read_checkpoint((out / "checkpoint.h5").string()).step}));
  EXPECT_GT(shear.front(), compressed);
}

TEST(SnapshotHook, IntervalKeyIsValidated) {
  EXPECT_THROW(parse_scene(test::kTwoListedGrains + "[output]\nsnapshot_interval = -1\n", "s.toml"),
               SceneError);
  try {
    parse_scene(test::kTwoListedGrains + "[output]\nsnapshot_interval = 1.5\n", "s.toml");
    FAIL() << "a fractional interval was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("output.snapshot_interval"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parse_scene(test::kTwoListedGrains + "[output]\nsnapshot_interval = 0\n", "s.toml")
                .snapshot_interval, 0);
}

}  // namespace
}  // namespace quicksand
