// The background damping that settles a sample (Simulation::damping): a free grain's velocity and
// spin decay as exp(-c t), the box's own strain is not damped, the scene puts it in the
// compression only, and a checkpoint keeps it.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "engine/checkpoint.hpp"
#include "engine/hdf5_file.hpp"
#include "engine/measure.hpp"
#include "engine/runner.hpp"
#include "engine/simulation.hpp"
#include "engine/snapshot.hpp"
#include "engine/triaxial.hpp"
#include "engine_test_support.hpp"
#include "scene_error.hpp"

namespace quicksand {
namespace {

// One grain of radius 0.5 mm in the middle of a 1 cm box, out of the walls' reach.
Simulation free_grain(double damping) {
  Simulation s;
  s.material = test::paper_material(0.0, 0.2);
  s.grains.add(0, {0.005, 0.005, 0.005}, 0.5e-3, test::kDensity);
  s.box = Box::around({0.0, 0.0, 0.0}, {0.01, 0.01, 0.01});
  s.dt = 1e-7;
  s.skin = 0.05e-3;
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

TEST(Damping, NoneByDefault) {
  Simulation s = free_grain(0.0);
  s.grains.velocity[0] = {0.01, 0.0, 0.0};
  s.refresh_forces();
  for (int k = 0; k < 1000; ++k) s.advance();
  EXPECT_EQ(s.grains.velocity[0].x, 0.01);
}

// The walls squeeze the box: x_min moves in at 1 mm/s, x_max at 3 mm/s (towards the sample), so
// the strain velocity runs linearly from +1 mm/s at x_min to -3 mm/s at x_max.
TEST(Damping, TheBoxStrainIsNotDamped) {
  Simulation s = free_grain(1000.0);
  s.box.walls[0].control = s.box.walls[1].control = WallControl::velocity;
  s.box.walls[0].inward_speed = 1e-3;
  s.box.walls[1].inward_speed = 3e-3;
  EXPECT_DOUBLE_EQ(s.box.strain_velocity({0.0, 0.002, 0.0}).x, 1e-3);
  EXPECT_DOUBLE_EQ(s.box.strain_velocity({0.01, 0.0, 0.003}).x, -3e-3);
  EXPECT_DOUBLE_EQ(s.box.strain_velocity({0.0025, 0.0, 0.0}).x, 0.0);
  EXPECT_EQ(s.box.strain_velocity({0.0025, 0.007, 0.001}).y, 0.0);  // fixed walls: no strain
  // A grain moving with the strain feels no damping; one at rest where the strain moves at
  // -1 mm/s (the middle) is pushed along it with m c 1 mm/s.
  s.grains.velocity[0] = s.box.strain_velocity(s.grains.position[0]);
  s.refresh_forces();
  EXPECT_EQ(norm(s.grains.force[0]), 0.0);
  s.grains.velocity[0] = {};
  s.refresh_forces();
  const double m = 1.0 / s.grains.inv_mass[0];
  EXPECT_NEAR(s.grains.force[0].x, -m * 1000.0 * 1e-3, 1e-12 * m);
}

// A grain at rest in the middle of the squeezing box above is dragged along the strain (-1 mm/s
// there): the kinetic energy it gains came from the damping's moving reference, which
// Simulation::damping_work counts for the blow-up guard. Energy balance: gained = supplied -
// dissipated, so the gain is positive and at most the supply (to the leapfrog's 1e-6 of it).
TEST(Damping, TheSupplyOfTheMovingReferenceIsCounted) {
  Simulation s = free_grain(1000.0);
  s.box.walls[0].control = s.box.walls[1].control = WallControl::velocity;
  s.box.walls[0].inward_speed = s.box.walls[0].velocity = 1e-3;
  s.box.walls[1].inward_speed = s.box.walls[1].velocity = 3e-3;
  s.refresh_forces();
  for (int k = 0; k < 20000; ++k) s.advance();  // c t = 2
  const double gained = energies(s).kinetic;
  EXPECT_GT(gained, 0.0);
  EXPECT_LE(gained, s.damping_work * (1.0 + 1e-6));
  // Dragged up from rest, v = u (1 - exp(-c t)): by c t = 2 the supply is m u^2 (1 - e^-2) and
  // the gain m u^2 (1 - e^-2)^2 / 2. Tolerance 1% (u drifts by 0.1% as the walls close in).
  const double m = 1.0 / s.grains.inv_mass[0], mu2 = m * 1e-3 * 1e-3, f = 1.0 - std::exp(-2.0);
  EXPECT_NEAR(s.damping_work, mu2 * f, 0.01 * mu2 * f);
  EXPECT_NEAR(gained, 0.5 * mu2 * f * f, 0.01 * mu2 * f * f);
}

// End to end: the squeeze of a cloud at solid fraction 0.3 drags its grains inwards, kinetic
// energy that neither the start nor the walls supplied (the energy guard stopped this run at step
// 100 before it counted the damping's supply); the run completes, with the damping in its checkpoint.
TEST(Damping, DampedSqueezeIsNotABlowUp) {
  const Scene scene = parse_scene(R"(
seed = 2
[grains]
count = 200
radius = [0.45e-3, 0.9e-3]
solid_fraction = 0.3
[material]
mu = 0.0
[walls]
all = { control = "servo", stress = 5.0e3 }
[run]
steps = 20000
damping = 1.0e4
)", "damped.toml");
  RunOptions o;
  o.out_dir = std::filesystem::temp_directory_path() / "quicksand-damped-squeeze";
  o.overwrite = true;
  std::ostringstream log;
  const RunResult r = run_scene(scene, o, log);
  EXPECT_EQ(r.outcome, RunOutcome::completed) << log.str();
  const Snapshot end = read_checkpoint((o.out_dir / "checkpoint.h5").string());
  EXPECT_EQ(end.damping, 1.0e4);
  std::filesystem::remove_all(o.out_dir);
}

const std::string kTriaxial = R"(
[grains]
count = 10
radius = [0.45e-3, 0.9e-3]
solid_fraction = 0.3
[compression]
mu = 0.0
steps = 1000
damping = 500.0
[shear]
axial_strain = 0.01
)";

TEST(Damping, SceneDampsTheCompressionOnly) {
  const StageScenes stages = stage_scenes(parse_scene(kTriaxial, "s.toml"));
  EXPECT_EQ(stages.compression.damping, 500.0);
  EXPECT_EQ(stages.shear.damping, 0.0);
  const std::string plain = "[grains]\ncount = 10\nradius = [0.45e-3, 0.9e-3]\nsolid_fraction = 0.3\n[run]\nsteps = 10\ndamping = 20.0\n";
  EXPECT_EQ(parse_scene(plain, "p.toml").damping, 20.0);
  EXPECT_NE(test::scene_error(kTriaxial + "[run]\ndamping = 5.0\n").find("key 'run.damping'"), std::string::npos);
  std::string negative = kTriaxial;
  negative.replace(negative.find("500.0"), 5, "-1.0");
  EXPECT_NE(test::scene_error(negative).find("key 'compression.damping'"), std::string::npos);
}

// The stored forces include the damping, so a checkpoint says which; files written before the
// attribute existed (no damping then) read as 0.
TEST(Damping, CheckpointKeepsIt) {
  const std::string path = (std::filesystem::temp_directory_path() / "quicksand-damping.h5").string();
  Simulation s = free_grain(250.0);
  write_checkpoint(path, capture(s, "0"));
  EXPECT_EQ(read_checkpoint(path).damping, 250.0);
  {
    hdf5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_GE(H5Adelete(file, "damping"), 0);
  }
  EXPECT_EQ(read_checkpoint(path).damping, 0.0);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace quicksand
