// Scene keys that no other test sets, each shown to take effect: fixed grains, density, the box's
// min/max, per-wall controls, the servo's gain and speed cap, and the triaxial keys that reach
// their stages (compression.equilibrium, interval, damping; shear.steps, strain_rate).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/scene/scene.hpp"
#include "engine/scene/scene_setup.hpp"
#include "engine/protocol/triaxial.hpp"
#include "engine_test_support.hpp"

using namespace quicksand;
using test::set_up;

namespace {

// 50 generated grains squeezed by servo walls at 5 kPa; the extras are added to their tables, and
// `extra` at the end.
std::string cloud(const std::string& grains_extra = "", const std::string& extra = "",
                  const std::string& walls_extra = "") {
  return "seed = 7\n[grains]\ncount = 50\nradius = [0.45e-3, 0.9e-3]\nsolid_fraction = 0.3\n" +
         grains_extra + "\n[walls]\nall = { control = \"servo\", stress = 5.0e3 }\n" + walls_extra +
         "\n[run]\nsteps = 10\n" + extra;
}

std::size_t index_of(const Grains& g, std::int64_t id) {
  return static_cast<std::size_t>(std::find(g.id.begin(), g.id.end(), id) - g.id.begin());
}

}  // namespace

// In the dense packing squeezed from 5 to 8 kPa every grain moves, but the fixed ones.
TEST(SceneKeys, FixedGrainsNeverMove) {
  Simulation s = set_up(parse_scene(std::string("[grains]\nfile = \"") + QUICKSAND_TEST_DATA +
                                       "/packing5k_2000.txt\"\nfixed = [0, 3]\n[walls]\n"
                                       "all = { control = \"servo\", stress = 8.0e3 }\n[run]\nsteps = 10\n",
                                   "fixed.toml"));
  const Grains before = s.grains;
  for (int k = 0; k < 200; ++k) s.advance();
  for (std::int64_t id : {0, 3}) {
    const std::size_t i = index_of(s.grains, id), j = index_of(before, id);
    EXPECT_TRUE(s.grains.fixed(i));
    EXPECT_EQ(s.grains.position[i], before.position[j]) << "grain " << id;
  }
  EXPECT_NE(s.grains.position[index_of(s.grains, 1)], before.position[index_of(before, 1)]);
}

TEST(SceneKeys, DensitySetsTheMass) {
  const Simulation light = set_up(parse_scene(cloud("density = 1500.0"), "light.toml"));
  const Simulation plain = set_up(parse_scene(cloud(), "plain.toml"));
  for (std::int64_t id : {0, 17, 49}) {
    const std::size_t i = index_of(light.grains, id), j = index_of(plain.grains, id);
    EXPECT_NEAR(light.grains.inv_mass[i] / plain.grains.inv_mass[j], 2.0, 1e-12);
  }
}

TEST(SceneKeys, BoxMinAndMaxPlaceTheWalls) {
  const Simulation s = set_up(parse_scene(
      cloud("", "[box]\nmin = [-0.01, -0.02, -0.005]\nmax = [0.012, 0.011, 0.013]\n"), "box.toml"));
  const double expected[6] = {-0.01, 0.012, -0.02, 0.011, -0.005, 0.013};
  for (int w = 0; w < Box::kWalls; ++w) EXPECT_EQ(s.box.walls[w].position, expected[w]) << Box::name(w);
}

TEST(SceneKeys, TheMostSpecificWallControlWins) {
  const Scene scene = parse_scene(
      cloud("", "", "x_min = { control = \"fixed\" }\nz = { control = \"velocity\", velocity = 0.01 }\n"),
      "walls.toml");
  const Simulation s = set_up(scene);
  EXPECT_EQ(s.box.walls[kXMin].control, WallControl::fixed);
  for (int w : {1, 2, 3}) EXPECT_EQ(s.box.walls[w].control, WallControl::servo) << Box::name(w);
  for (int w : {4, 5}) {
    EXPECT_EQ(s.box.walls[w].control, WallControl::velocity) << Box::name(w);
    EXPECT_EQ(s.box.walls[w].inward_speed, 0.01) << Box::name(w);
  }
}

// A cloud far from the walls: every servo wall's demand is far above the cap, so after one step
// each moves in at exactly servo_max_speed; the gain is the scene's.
TEST(SceneKeys, ServoGainAndSpeedCap) {
  Simulation s = set_up(parse_scene(cloud("", "", "servo_gain = 0.3\nservo_max_speed = 0.02\n"), "servo.toml"));
  EXPECT_EQ(s.box.servo.gain, 0.3);
  EXPECT_EQ(s.box.servo.max_speed, 0.02);
  s.advance();
  for (int w = 0; w < Box::kWalls; ++w) EXPECT_EQ(s.box.walls[w].inward_speed, 0.02) << Box::name(w);
}

TEST(SceneKeys, TriaxialKeysReachTheirStages) {
  const Scene scene = parse_scene(
      "seed = 7\n[grains]\ncount = 50\nradius = [0.45e-3, 0.9e-3]\nsolid_fraction = 0.3\n"
      "[compression]\nmu = 0.1\nstress = 4.0e3\nsteps = 5000\ninterval = 77\ndamping = 123.0\n"
      "equilibrium = { stress_tolerance = 0.02, unbalanced = 0.03, kinetic_ratio = 0.04 }\n"
      "[shear]\nstrain_rate = 0.5\naxial_strain = 0.002\nsteps = 999\n",
      "triaxial.toml");
  const StageScenes st = stage_scenes(scene);
  EXPECT_EQ(st.compression.steps, 5000);
  EXPECT_EQ(st.compression.output_interval, 77);
  EXPECT_EQ(st.compression.damping, 123.0);
  EXPECT_EQ(st.compression.equilibrium.stress_tolerance, 0.02);
  EXPECT_EQ(st.compression.equilibrium.unbalanced, 0.03);
  EXPECT_EQ(st.compression.equilibrium.kinetic_ratio, 0.04);
  EXPECT_EQ(st.compression.material.mu, 0.1);
  for (const WallSpec& w : st.compression.walls) EXPECT_EQ(w.stress, 4.0e3);
  EXPECT_EQ(st.shear.steps, 999);
  EXPECT_EQ(st.shear.until.axial_strain, 0.002);
  for (int w : {4, 5}) {
    EXPECT_EQ(st.shear.walls[w].strain_rate, 0.5);
    EXPECT_EQ(st.shear.walls[w].inertial_number, 0.0);  // a strain rate replaces the default I
  }
  EXPECT_EQ(st.shear.damping, 0.0);  // the shear is never damped
}

// What the gain means: one fixed grain pressed into a servo wall (the others far away) and the
// stress excess shrinks by (1 - gain) every step, the wall closing gain x the excess through the
// contact's spring (a factor or a sign in the servo law fails it). The cap is out of reach.
// Tolerance 1e-6 of the ratio (round-off of the overlap's differences, about 1e-9).
TEST(SceneKeys, ServoGainClosesThatShareOfTheExcessEachStep) {
  for (const double gain : {0.3, 0.6}) {
    const test::SingleThread serial;
    Simulation s;
    s.material = test::paper_material(/*mu=*/0.0, /*e=*/0.2);
    const double r = 0.6e-3, far = 20.0 * r;
    s.box = Box::around({0.0, -far, -far}, {far, far, far});
    s.grains.add(0, {r - 1e-3 * r, 0.0, 0.0}, r, test::kDensity, /*fixed=*/true);
    s.box.walls[kXMin].control = WallControl::servo;
    s.box.walls[kXMin].target_stress = 0.2 * s.material.kn * 1e-3 * r / s.box.area(kXMin);
    s.box.servo = {gain, /*max_speed=*/100.0};  // m/s; the law asks for 1.4 m/s at most
    s.dt = 1e-7;
    s.skin = 0.1 * r;
    s.prepare(false);
    s.refresh_forces();
    auto excess = [&] { return s.box.stress(kXMin) - s.box.walls[kXMin].target_stress; };
    s.advance();  // the speed is set from a step's forces and moves the wall in the next step
    double before = excess();
    ASSERT_GT(before, 0.0);
    for (int k = 0; k < 5; ++k) {
      s.advance();
      const double now = excess();
      EXPECT_NEAR(now / before, 1.0 - gain, 1e-6) << "gain " << gain << ", step " << k;
      before = now;
    }
  }
}
