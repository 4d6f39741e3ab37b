// Scene files: every class of bad input stops with a message naming the file, the line, the key
// and what was expected; good files give the settings they say.
#include <gtest/gtest.h>

#include <numbers>

#include <string>

#include "engine/core/random.hpp"
#include "engine/scene/scene.hpp"
#include "engine/scene/scene_setup.hpp"
#include "engine_test_support.hpp"
#include "scene_error.hpp"

using namespace quicksand;

namespace {

const std::string kGood = R"(
seed = 7
[grains]
count = 50
radius = [0.45e-3, 0.9e-3]
solid_fraction = 0.2
[material]
mu = 0.3
[walls]
all = { control = "servo", stress = 5.0e3 }
z = { control = "velocity", velocity = 0.01 }
[run]
steps = 10
)";

std::string error_of(const std::string& text) { return test::scene_error(text); }

void expect_error(const std::string& text, std::initializer_list<std::string> parts) {
  const std::string msg = error_of(text);
  ASSERT_FALSE(msg.empty()) << "no error for:\n" << text;
  for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

const std::string& kListed = test::kTwoListedGrains;

}  // namespace

TEST(Scene, GoodFileGivesItsSettings) {
  const Scene s = parse_scene(kGood, "good.toml");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.grains.count, 50);
  EXPECT_DOUBLE_EQ(s.material.mu, 0.3);
  EXPECT_DOUBLE_EQ(s.material.kn, 1e6);  // Table I default
  EXPECT_EQ(s.walls[kXMin].control, WallControl::servo);
  EXPECT_DOUBLE_EQ(s.walls[kYMax].stress, 5e3);
  EXPECT_EQ(s.walls[kZMin].control, WallControl::velocity);  // "z" overrides "all"
  EXPECT_DOUBLE_EQ(s.walls[kZMax].inward_speed, 0.01);
  EXPECT_EQ(error_of(kGood), "");
}

TEST(Scene, UnknownKeyIsNamedWithItsLine) {
  expect_error(replace(kGood, "mu = 0.3", "muu = 0.3"), {"bad.toml:8:", "unknown key 'material.muu'", "expected one of", "mu"});
  expect_error(kGood + "[outptu]\ninterval = 3\n", {"unknown key 'outptu'"});
}

TEST(Scene, WrongTypeSaysWhatWasExpected) {
  expect_error(replace(kGood, "mu = 0.3", "mu = \"high\""), {"bad.toml:8:", "key 'material.mu'", "expected a friction coefficient >= 0", "high"});
  expect_error(replace(kGood, "steps = 10", "steps = 1.5"), {"key 'run.steps'", "expected a number of steps >= 1"});
  expect_error(replace(kGood, "count = 50", "count = [50]"), {"key 'grains.count'"});
}

TEST(Scene, ImpossibleValuesAreRefused) {
  expect_error(replace(kGood, "radius = [0.45e-3, 0.9e-3]", "radius = [-0.45e-3, 0.9e-3]"), {"key 'grains.radius'", "0 < r_min <= r_max"});
  expect_error(replace(kGood, "mu = 0.3", "mu = -0.1"), {"key 'material.mu'", ">= 0", "-0.1"});
  expect_error(replace(kGood, "mu = 0.3", "restitution = 1.5"), {"key 'material.restitution'", "(0, 1]"});
  expect_error(replace(kGood, "mu = 0.3", "restitution = 0"), {"key 'material.restitution'"});
  expect_error(replace(kGood, "mu = 0.3", "kn = -1e6"), {"key 'material.kn'"});
  expect_error(replace(kGood, "stress = 5.0e3", "stress = -5.0e3"), {"key 'walls.all.stress'"});
  expect_error(replace(kGood, "control = \"servo\"", "control = \"spring\""), {"key 'walls.all.control'", "'servo'"});
  expect_error(replace(kGood, "[walls]", "[walls]\naffine = 1"), {"key 'walls.affine'", "true or false"});
}

TEST(Scene, OverlappingListedGrainsAreNamed) {
  // Centres 2.1 mm apart, radii 1 mm each: no overlap; 1.9 mm: 0.1 mm overlap.
  EXPECT_EQ(error_of(kListed), "");
  expect_error(replace(kListed, "0.0041", "0.0039"), {"key 'grains.list'", "grains 0 and 1 overlap", "max_initial_overlap"});
}

TEST(Scene, BoxTooSmallForTheGrains) {
  expect_error(replace(kListed, "size = [0.01, 0.01, 0.01]", "size = [0.004, 0.01, 0.01]"), {"key 'box'", "too small", "grain 1"});
  expect_error(replace(kGood, "solid_fraction = 0.2", "solid_fraction = 0.2\n[box]\nsize = [0.002, 0.002, 0.002]"), {"key 'box'", "too small"});
  expect_error(replace(kGood, "solid_fraction = 0.2", "solid_fraction = 0.7"), {"key 'grains.solid_fraction'", "(0, 0.45]"});
}

// The bound itself is allowed: a box made from solid_fraction = 0.45 gives it back within
// rounding, so it is never refused as too small (it was, at the old bound 0.5: "would be 0.5,
// expected at most 0.5"); such a cloud is placed or refused naming the grain that found no place.
TEST(Scene, SolidFractionAtItsBoundIsNotRefusedByRounding) {
  const Scene s = parse_scene(replace(kGood, "solid_fraction = 0.2", "solid_fraction = 0.45"), "bound.toml");
  Simulation sim;
  Rng rng(s.seed);
  try {
    build_state(s, rng, sim);
    EXPECT_EQ(sim.grains.size(), 50u);
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("could not place grain"), std::string::npos) << e.what();
  }
}

TEST(Scene, TimeStepAboveTheStabilityLimitIsRefused) {
  // dt_crit for these grains is about 4.7e-7 s; 1e-6 s is above it.
  expect_error(replace(kGood, "steps = 10", "steps = 10\ndt = 1e-6"), {"key 'run.dt'", "stability limit dt_crit", "stability_study"});
  EXPECT_EQ(error_of(replace(kGood, "steps = 10", "steps = 10\ndt = 1e-6\nstability_study = true")), "");
  expect_error(replace(kGood, "steps = 10", "steps = 10\ndt_safety = 2"), {"key 'run.dt_safety'"});
}

TEST(Scene, BrokenFilesAndMissingParts) {
  expect_error("[grains\ncount = 3", {"bad.toml:1:", "not valid TOML"});
  expect_error(replace(kGood, "[run]\nsteps = 10", ""), {"missing table [run]", "steps"});
  expect_error("[grains]\nfile = \"no-such-packing.txt\"\n[run]\nsteps = 1\n", {"key 'grains.file'", "no-such-packing.txt"});
  expect_error(replace(kGood, "count = 50", "count = 50\nfile = \"x.txt\""), {"exactly one of"});
  try {
    load_scene("/no/such/scene.toml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/scene.toml"), std::string::npos);
  }
}

TEST(Scene, GeneratorIsSeededAndLoose) {
  const Scene s = parse_scene(kGood, "good.toml");
  Simulation a, b;
  Rng ra(s.seed), rb(s.seed);
  build_state(s, ra, a);
  build_state(s, rb, b);
  ASSERT_EQ(a.grains.size(), 50u);
  EXPECT_EQ(a.grains.position, b.grains.position);  // same seed, same cloud, bit for bit
  // Loose: the grains fill the scene's solid fraction of the cubic box, to rounding (a guard: the
  // box is sized from that fraction; the cloud is checked free of deep overlaps below).
  double solid = 0.0;
  for (double r : a.grains.radius) solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  EXPECT_NEAR(solid / a.box.volume(), 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(a.box.length(0), a.box.length(2));
  // Another seed, another cloud.
  Simulation c;
  Rng rc(s.seed + 1);
  build_state(s, rc, c);
  ASSERT_EQ(c.grains.size(), a.grains.size());
  EXPECT_NE(c.grains.position, a.grains.position);
  EXPECT_NE(c.grains.radius, a.grains.radius);
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    EXPECT_GE(a.grains.radius[i], 0.45e-3);
    EXPECT_LE(a.grains.radius[i], 0.9e-3);
    for (std::size_t j = i + 1; j < a.grains.size(); ++j)
      EXPECT_GE(norm(a.grains.position[i] - a.grains.position[j]), a.grains.radius[i] + a.grains.radius[j]);
  }
}
