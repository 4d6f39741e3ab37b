// The background damping that settles a sample (Simulation::damping): a free grain's velocity and
// spin decay as exp(-c t); a run switches it on once its walls hold their stress, and a restart
// keeps it; a checkpoint stores it (the triaxial scene's [compression] damping: protocol_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <utility>
#include <sstream>

#include "engine/io/checkpoint.hpp"
#include "engine/core/measure.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/saved_state.hpp"
#include "engine/protocol/triaxial.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

namespace fs = std::filesystem;

// One grain of radius 0.5 mm in the middle of a 1 cm box, out of the walls' reach.
Simulation free_grain(double damping) {
  Simulation s = test::one_grain();
  s.material.mu = 0.0;
  s.damping = damping;
  s.prepare(false);
  return s;
}

// Leapfrog with a force of the half-step velocity multiplies it by (1 - c dt) a step: after
// c t = 1 at c dt = 1e-4 the decay is exp(-1) to 5e-5. Tolerance 1e-3 (relative): a damping twice
// or half as strong gives exp(-2) or exp(-1/2), 60% off.
TEST(Damping, FreeGrainSlowsAsExpMinusCt) {
  const double c = 1000.0;  // 1/s
  Simulation s = free_grain(c);
  const Vec3 v0{0.01, -0.02, 0.005}, w0{10.0, 0.0, -5.0};
  s.grains.velocity[0] = v0;
  s.grains.angular_velocity[0] = w0;
  s.refresh_forces();
  const int steps = static_cast<int>(std::lround(1.0 / (c * s.dt)));
  for (int k = 0; k < steps; ++k) s.advance();
  const double expected = std::exp(-c * s.time);
  EXPECT_NEAR(norm(s.grains.velocity[0]) / norm(v0), expected, 1e-3 * expected);
  EXPECT_NEAR(norm(s.grains.angular_velocity[0]) / norm(w0), expected, 1e-3 * expected);
  // The direction is kept: the force is opposite to the velocity.
  EXPECT_NEAR(dot(s.grains.velocity[0], v0) / (norm(s.grains.velocity[0]) * norm(v0)), 1.0, 1e-12);
}

// A scene without the key has no damping, in its run and in a triaxial compression, and a free grain
// under the simulation's default keeps its velocity exactly.
TEST(Damping, NoneByDefault) {
  EXPECT_EQ(parse_scene(test::kTwoListedGrains, "two.toml").damping, 0.0);
  const Scene triaxial = load_scene(std::string(QUICKSAND_TEST_DATA) + "/tiny_triaxial.toml");
  EXPECT_EQ(stage_scenes(triaxial).compression.damping, 0.0);
  Simulation s = test::one_grain();
  s.material.mu = 0.0;
  s.prepare(false);
  s.grains.velocity[0] = {0.01, 0.0, 0.0};
  s.refresh_forces();
  for (int k = 0; k < 1000; ++k) s.advance();
  EXPECT_EQ(s.grains.velocity[0].x, 0.01);
}

// [run] damping waits for the servo to hold its stress: a servo compression of a cloud at solid
// fraction 0.3 is far from its 5 kPa after 2000 steps (undamped), the 5 kPa packing of tests/data
// holds it at once (damped from the first check, step 100), and its restart keeps the damping on.
// With an affine squeeze the servo holds the sample's mean stress, which the walls' own reaches
// only at rest (docs/physics.md section 6): the same switch, on the sample's stress.
void expect_damping_waits_for_the_stress(bool affine) {
  const std::string settings = std::string(R"(
[walls]
all = { control = "servo", stress = 5.0e3 }
affine = )") + (affine ? "true" : "false") + R"(
[material]
mu = 0.0
[run]
steps = 2000
damping = 1.0e4
)";
  const std::string held_log = affine ? "the sample holds its stress at step 100: damping 10000"
                                      : "the walls hold their stress at step 100: damping 10000";
  const fs::path dir = fs::temp_directory_path() / (std::string("quicksand-damping-settle-") + (affine ? "affine" : "walls"));
  auto run = [&](const std::string& grains, const fs::path& out, std::optional<fs::path> restart = {}) {
    RunOptions o;
    o.out_dir = out;
    o.overwrite = true;
    o.restart = restart;
    std::ostringstream log;
    EXPECT_EQ(run_scene(parse_scene(grains + settings, (dir / "s.toml").string()), o, log).outcome,
              RunOutcome::completed) << log.str();
    return std::pair{read_checkpoint((out / "checkpoint.h5").string()).damping, log.str()};
  };
  const auto cloud = run("seed = 2\n[grains]\ncount = 200\nradius = [0.45e-3, 0.9e-3]\nsolid_fraction = 0.3\n",
                         dir / "cloud");
  EXPECT_EQ(cloud.first, 0.0) << cloud.second;
  const std::string packed = "[grains]\nfile = \"" + std::string(QUICKSAND_TEST_DATA) + "/packing5k_2000.txt\"\n";
  const auto held = run(packed, dir / "packed");
  EXPECT_EQ(held.first, 1.0e4);
  EXPECT_NE(held.second.find(held_log), std::string::npos) << held.second;
  const auto again = run(packed, dir / "packed", dir / "packed" / "checkpoint.h5");
  EXPECT_EQ(again.first, 1.0e4);
  EXPECT_EQ(again.second.find("stress at step"), std::string::npos) << "switched on twice";
  fs::remove_all(dir);
}

TEST(Damping, ActsOnceTheWallsHoldTheirStress) { expect_damping_waits_for_the_stress(false); }
TEST(Damping, ActsOnceTheAffineSampleHoldsItsStress) { expect_damping_waits_for_the_stress(true); }

// The stored forces include the damping, so a checkpoint says which.
TEST(Damping, CheckpointKeepsIt) {
  const std::string path = (std::filesystem::temp_directory_path() / "quicksand-damping.h5").string();
  Simulation s = free_grain(250.0);
  write_checkpoint(path, capture(s, "0"));
  EXPECT_EQ(read_checkpoint(path).damping, 250.0);
  s.damping = 0.0;
  write_checkpoint(path, capture(s, "0"));
  EXPECT_EQ(read_checkpoint(path).damping, 0.0);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace quicksand
