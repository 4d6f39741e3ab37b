// The run loop: checkpoints restart bit-identically, a blow-up is caught with the last good state
// kept on disk, an interrupted run leaves a checkpoint, and a corrupt checkpoint is named.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <new>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/io/checkpoint.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"

using namespace quicksand;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("quicksand-test-" + name);
  fs::remove_all(p);
  return p;
}

// The dense 2000-grain packing, squeezed by servo walls at 8 kPa (so grains move), friction and
// rolling resistance on: every kind of state (springs, walls, servo) takes part.
std::string packing_scene(const std::string& run_extra, const std::string& limits = "",
                          const std::string& walls_extra = "") {
  return std::string("[grains]\nfile = \"") + QUICKSAND_TEST_DATA + "/packing5k_2000.txt\"\n" +
         "[material]\nrolling_stiffness = 0.12\n[walls]\nall = { control = \"servo\", stress = 8.0e3 }\n" +
         walls_extra + "\n[run]\n" + run_extra + "\n[output]\ninterval = 50\n[limits]\n" + limits + "\n";
}

RunResult run(const std::string& text, const fs::path& out, std::optional<fs::path> restart = {},
              const std::atomic<bool>* stop = nullptr) {
  const Scene scene = parse_scene(text, (out.string() + ".toml"));
  RunOptions o;
  o.out_dir = out;
  o.restart = restart;
  o.stop = stop;
  std::ostringstream log;
  return run_scene(scene, o, log);
}

}  // namespace

// Two states bit for bit: grains, time, walls and the friction history (which must be there).
void expect_same_state(const SavedState& a, const SavedState& b, const fs::path& other) {
  EXPECT_EQ(a.step, b.step) << other;
  EXPECT_EQ(a.grains.id, b.grains.id) << other;
  EXPECT_EQ(a.grains.position, b.grains.position) << other;
  EXPECT_EQ(a.grains.velocity, b.grains.velocity) << other;
  EXPECT_EQ(a.grains.angular_velocity, b.grains.angular_velocity) << other;
  EXPECT_EQ(a.time, b.time);
  for (int w = 0; w < 6; ++w) EXPECT_EQ(a.box.walls[w].position, b.box.walls[w].position) << other;
  ASSERT_EQ(a.springs.size(), b.springs.size());
  ASSERT_GT(a.springs.size(), 1000u);  // friction history really was carried
  for (std::size_t k = 0; k < a.springs.size(); ++k) {
    EXPECT_EQ(a.springs[k].springs.tangential, b.springs[k].springs.tangential);
    EXPECT_EQ(a.springs[k].springs.rolling, b.springs[k].springs.rolling);
  }
}

// 400 steps straight against 200 + 200 from the checkpoint: the same state bit for bit.
void expect_restart_bit_identical(const std::string& walls_extra, const std::string& name) {
  const fs::path straight = scratch(name + "straight"), first = scratch(name + "first"),
                 second = scratch(name + "second");
  ASSERT_EQ(run(packing_scene("steps = 400", "", walls_extra), straight).outcome, RunOutcome::completed);
  ASSERT_EQ(run(packing_scene("steps = 200", "", walls_extra), first).outcome, RunOutcome::completed);
  ASSERT_EQ(run(packing_scene("steps = 200", "", walls_extra), second, first / "checkpoint.h5").outcome,
            RunOutcome::completed);
  const SavedState a = read_checkpoint((straight / "checkpoint.h5").string());
  EXPECT_EQ(a.step, 400);
  expect_same_state(a, read_checkpoint((second / "checkpoint.h5").string()), second);
}

TEST(Run, CheckpointRestartIsBitIdentical) { expect_restart_bit_identical("", "walls-"); }

// The affine servo reads sums over the contacts every step: they must not depend on when the list
// was rebuilt (a restart relists), nor on the untouching pairs it holds. The z walls squeeze to
// 40 kPa so that the grains move and the lists differ (summed in blocks of listed pairs, the
// restart's last bits differ from step 201 on: this test fails).
TEST(Run, AffineCheckpointRestartIsBitIdentical) {
  expect_restart_bit_identical("affine = true\nz = { control = \"servo\", stress = 4.0e4 }", "affine-");
}

TEST(Run, BlowUpIsCaughtAndTheLastGoodStateKept) {
  // dt = 5e-6 s is about 10 dt_crit: the dense packing explodes within a few steps.
  const fs::path out = scratch("blowup");
  const RunResult r = run(packing_scene("steps = 2000\ndt = 5e-6\nstability_study = true", "check_interval = 10"), out);
  ASSERT_EQ(r.outcome, RunOutcome::blew_up);
  EXPECT_NE(r.message.find("blew up"), std::string::npos);
  EXPECT_NE(r.message.find("last good state"), std::string::npos);
  EXPECT_LT(r.steps, 2000);
  const SavedState good = read_checkpoint((out / "checkpoint.h5").string());
  EXPECT_LT(good.step, r.steps);
  for (const Vec3& x : good.grains.position) ASSERT_TRUE(std::isfinite(norm2(x)));
  EXPECT_TRUE(fs::exists(out / "run.json"));
}

// An error inside a step (here out of memory, thrown by the caller's callback at step 230, which
// the guard last checked at 200): the stage stops as after a blow-up, with the last good state in
// the checkpoint, run.json saying so, and the continuation from it ends as the uninterrupted run.
TEST(Run, AnErrorInsideAStepKeepsTheLastGoodState) {
  const std::string text = packing_scene("steps = 400", "check_interval = 50");
  const Scene scene = parse_scene(text, "failing.toml");
  const fs::path straight = scratch("fail-straight"), out = scratch("fail");
  ASSERT_EQ(run(text, straight).outcome, RunOutcome::completed);
  RunOptions o;
  o.out_dir = out;
  o.outputs.callback_interval = 10;
  o.outputs.callback = [](Simulation& s) {
    if (s.step == 230) throw std::bad_alloc();
    return true;
  };
  std::ostringstream log;
  const RunResult r = run_scene(scene, o, log);
  ASSERT_EQ(r.outcome, RunOutcome::error) << r.message;
  EXPECT_NE(r.message.find("error after step 230: out of memory (std::bad_alloc). The last good state (step 200) is in " +
                           (out / "checkpoint.h5").string()),
            std::string::npos) << r.message;
  EXPECT_EQ(read_checkpoint((out / "checkpoint.h5").string()).step, 200);
  std::ifstream info(out / "run.json");
  const nlohmann::json outcome = nlohmann::json::parse(info)["outcome"];
  EXPECT_EQ(outcome["status"], "error");
  EXPECT_EQ(outcome["final_step"], 200);  // run.json describes the state it kept
  EXPECT_EQ(run(text, out, out / "checkpoint.h5").outcome, RunOutcome::completed);
  expect_same_state(read_checkpoint((straight / "checkpoint.h5").string()),
                    read_checkpoint((out / "checkpoint.h5").string()), out);
}

TEST(Run, StableStepDoesNotTripTheGuard) {
  const RunResult r = run(packing_scene("steps = 600", "check_interval = 10"), scratch("stable"));
  EXPECT_EQ(r.outcome, RunOutcome::completed) << r.message;
}

TEST(Run, InterruptedRunLeavesACheckpointToResumeFrom) {
  const std::atomic<bool> stop{true};
  const fs::path out = scratch("interrupt");
  const RunResult r = run(packing_scene("steps = 1000"), out, {}, &stop);
  EXPECT_EQ(r.outcome, RunOutcome::interrupted);
  EXPECT_EQ(read_checkpoint((out / "checkpoint.h5").string()).step, 1);
  EXPECT_NE(r.message.find("--restart"), std::string::npos);
}

// The caller's callback (the Python module's): at every multiple of its interval counted from the
// stage's start, after that step; false stops the stage with its checkpoint, and a continuation
// calls it at the same steps.
TEST(Run, CallbackIsCalledAtItsIntervalAndCanStop) {
  const Scene scene = parse_scene(packing_scene("steps = 300"), "callback.toml");
  std::vector<std::int64_t> calls;
  RunOptions o;
  o.out_dir = scratch("callback");
  o.outputs.callback_interval = 70;
  o.outputs.callback = [&](Simulation& s) {
    calls.push_back(s.step);
    return s.step < 140;
  };
  std::ostringstream log;
  const RunResult stopped = run_scene(scene, o, log);
  EXPECT_EQ(stopped.outcome, RunOutcome::stopped);
  EXPECT_EQ(calls, (std::vector<std::int64_t>{70, 140}));
  EXPECT_EQ(read_checkpoint((o.out_dir / "checkpoint.h5").string()).step, 140);
  EXPECT_NE(stopped.message.find("--restart"), std::string::npos);
  o.restart = o.out_dir / "checkpoint.h5";
  o.outputs.callback = [&](Simulation& s) {
    calls.push_back(s.step);
    return true;
  };
  EXPECT_EQ(run_scene(scene, o, log).outcome, RunOutcome::completed);
  EXPECT_EQ(calls, (std::vector<std::int64_t>{70, 140, 210, 280}));
  // A new stage from that run's checkpoint (another directory) counts from its own start.
  const fs::path stopped_at = scratch("callback-stopped");
  fs::create_directories(stopped_at);
  calls.clear();
  o.restart = stopped_at / "checkpoint.h5";
  o.outputs.callback_interval = 100;
  o.outputs.callback = [&](Simulation& s) {
    calls.push_back(s.step);
    return true;
  };
  RunOptions first = o;
  first.restart.reset();
  first.out_dir = stopped_at;
  first.outputs.callback = [](Simulation& s) { return s.step < 140; };
  first.outputs.callback_interval = 140;
  ASSERT_EQ(run_scene(scene, first, log).outcome, RunOutcome::stopped);
  o.out_dir = scratch("callback-new-stage");
  EXPECT_EQ(run_scene(scene, o, log).outcome, RunOutcome::completed);
  EXPECT_EQ(calls, (std::vector<std::int64_t>{240, 340, 440}));
}

TEST(Run, CorruptCheckpointIsNamed) {
  const fs::path dir = scratch("corrupt");
  fs::create_directories(dir);
  const fs::path junk = dir / "junk.h5";
  std::ofstream(junk) << "not a checkpoint";
  try {
    read_checkpoint(junk.string());
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.h5"), std::string::npos);
  }
  // A real checkpoint cut short.
  const fs::path out = scratch("truncated");
  ASSERT_EQ(run(packing_scene("steps = 5"), out).outcome, RunOutcome::completed);
  const auto size = fs::file_size(out / "checkpoint.h5");
  fs::resize_file(out / "checkpoint.h5", size / 2);
  EXPECT_THROW(read_checkpoint((out / "checkpoint.h5").string()), CheckpointError);
  EXPECT_THROW(read_checkpoint((dir / "missing.h5").string()), CheckpointError);
}

TEST(Run, ExistingRunIsNotOverwritten) {
  const fs::path out = scratch("existing");
  ASSERT_EQ(run(packing_scene("steps = 5"), out).outcome, RunOutcome::completed);
  try {
    run(packing_scene("steps = 5"), out);
    FAIL() << "a second run overwrote the first";
  } catch (const RunDirectoryError& e) {
    EXPECT_NE(std::string(e.what()).find("holds a run already"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("--overwrite"), std::string::npos);
  }
  EXPECT_EQ(read_checkpoint((out / "checkpoint.h5").string()).step, 5);  // nothing was lost
  // Continuing the directory's own checkpoint is allowed (its steps count from the stage's start:
  // a finished stage goes on only when the scene asks for more), and so is an explicit overwrite.
  EXPECT_EQ(run(packing_scene("steps = 5"), out, out / "checkpoint.h5").steps, 5);
  EXPECT_EQ(read_checkpoint((out / "checkpoint.h5").string()).step, 5);
  EXPECT_EQ(run(packing_scene("steps = 10"), out, out / "checkpoint.h5").outcome, RunOutcome::completed);
  EXPECT_EQ(read_checkpoint((out / "checkpoint.h5").string()).step, 10);
  const Scene scene = parse_scene(packing_scene("steps = 5"), "overwrite.toml");
  RunOptions o;
  o.out_dir = out;
  o.overwrite = true;
  std::ostringstream log;
  EXPECT_EQ(run_scene(scene, o, log).outcome, RunOutcome::completed);
  EXPECT_EQ(read_checkpoint((out / "checkpoint.h5").string()).step, 5);
}
