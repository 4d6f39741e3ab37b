// Scene files: every class of bad input stops with a message naming the file, the line, the key
// and what was expected; good files give the settings they say.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/random.hpp"
#include "engine/io/run_record.hpp"
#include "engine/scene/generator.hpp"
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

// A sieve curve by mass: 20000 radii drawn by number reproduce the mass passing at every sieve and
// between them (log-linear) within 1.5 percentage points, and stay inside the curve's ends. The
// number weighting d^-3 is what makes it so: drawn as the mass is, D50 lands far above.
TEST(Grading, DrawnRadiiFollowTheSieveCurveByMass) {
  const Grading g{{0.8e-3, 1.2e-3, 2.0e-3}, {0.0, 0.4, 1.0}};
  Rng rng(11);
  const std::vector<double> r = draw_radii(20000, g, rng);
  for (double x : r) {
    EXPECT_GE(2.0 * x, 0.8e-3 * (1 - 1e-12));
    EXPECT_LE(2.0 * x, 2.0e-3 * (1 + 1e-12));
  }
  EXPECT_NEAR(mass_passing(r, 1.2e-3), 0.4, 0.015);
  const double mid_low = std::sqrt(0.8e-3 * 1.2e-3), mid_high = std::sqrt(1.2e-3 * 2.0e-3);
  EXPECT_NEAR(mass_passing(r, mid_low), 0.2, 0.015);  // half-way in ln d: half the segment's mass
  EXPECT_NEAR(mass_passing(r, mid_high), 0.7, 0.015);
  EXPECT_NEAR(g.diameter_passing(0.7), mid_high, 1e-15);
  // More grains than mass in the small sizes: by number, 0.8-1.2 mm holds (1/0.8^3 - 1/1.2^3) x 0.4
  // / ln 1.5 against (1/1.2^3 - 1/2^3) x 0.6 / ln(5/3): 72% of the grains.
  const auto small = std::count_if(r.begin(), r.end(), [](double x) { return 2.0 * x <= 1.2e-3; });
  EXPECT_NEAR(static_cast<double>(small) / 20000.0, 0.7195, 0.01);
}

// The log-normal grading: its table has the asked coefficient of uniformity (within 0.5%: 49
// log-linear points); 20000 grains drawn from it have the asked median D50 and D60 / D10 by mass
// within 2% at Cu = 1.5 and 2.5; and at every Cu the share of grains (by number) finer than D50
// is the closed form's within 1 point: with mass ~ phi(z) over z = ln(d / d50) / s kept between the
// 1% and 99% points z1, z99, number ~ phi(z) e^(-3 s z) = e^(9 s^2 / 2) phi(z + 3 s), so the share is
// (Phi(3 s) - Phi(z1 + 3 s)) / (Phi(z99 + 3 s) - Phi(z1 + 3 s)). At Cu = 4 the coarsest percent of
// the mass lies in a handful of grains (D99 / D1 = 80) and 20000 do not pin the mass median.
TEST(Grading, LognormalHasItsMedianAndUniformity) {
  auto cdf = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  const double z1 = -2.3263478740, z_kept_01 = -1.2372346, z_kept_06 = 0.2481737;  // Phi^-1 of 0.01, 0.108, 0.598
  for (const double cu : {1.5, 2.5, 4.0}) {
    const Grading g = Grading::lognormal(1.35e-3, cu);
    EXPECT_NEAR(g.diameter_passing(0.6) / g.diameter_passing(0.1), cu, 5e-3 * cu) << cu;
    Rng rng(5);
    const std::vector<double> r = draw_radii(20000, g, rng);
    if (cu < 3.0) {
      EXPECT_NEAR(diameter_passing(r, 0.5), 1.35e-3, 0.02 * 1.35e-3) << cu;
      EXPECT_NEAR(diameter_passing(r, 0.6) / diameter_passing(r, 0.1), cu, 0.02 * cu) << cu;
    }
    const double a = 3.0 * std::log(cu) / (z_kept_06 - z_kept_01);
    const double share = (cdf(a) - cdf(z1 + a)) / (cdf(-z1 + a) - cdf(z1 + a));
    const auto finer = std::count_if(r.begin(), r.end(), [](double x) { return 2.0 * x <= 1.35e-3; });
    EXPECT_NEAR(static_cast<double>(finer) / 20000.0, share, 0.01) << cu;
  }
}

// The grading keys in a scene: sieve or lognormal instead of radius, their bad values named, and
// run.json's record of the curve and of the grains' measured grading.
TEST(Grading, SceneKeysAreReadAndChecked) {
  const std::string sieve =
      replace(kGood, "radius = [0.45e-3, 0.9e-3]", "sieve = [[0.8e-3, 0], [1.2e-3, 40], [2.0e-3, 100]]");
  const Scene s = parse_scene(sieve, "sieve.toml");
  ASSERT_TRUE(s.grains.grading.has_value());
  EXPECT_EQ(s.grains.grading->passing, (std::vector<double>{0.0, 0.4, 1.0}));
  EXPECT_EQ(s.grains.radius_min, 0.4e-3);
  EXPECT_EQ(s.grains.radius_max, 1.0e-3);
  const Scene l = parse_scene(replace(kGood, "radius = [0.45e-3, 0.9e-3]", "lognormal = { d50 = 1.35e-3, cu = 2.5 }"), "l.toml");
  ASSERT_TRUE(l.grains.grading.has_value());
  EXPECT_EQ(*l.grains.grading, Grading::lognormal(1.35e-3, 2.5));

  expect_error(replace(kGood, "radius = [0.45e-3, 0.9e-3]", "radius = [0.45e-3, 0.9e-3]\nsieve = [[1e-3, 0], [2e-3, 100]]"),
               {"key 'grains.radius'", "exactly one of 'radius'", "found 2"});
  for (const char* bad : {"[[1e-3, 0], [0.9e-3, 100]]", "[[1e-3, 10], [2e-3, 100]]", "[[1e-3, 0], [2e-3, 90]]",
                          "[[1e-3, 0], [1.5e-3, 60], [2e-3, 50], [3e-3, 100]]", "[[1e-3, 0]]", "[[-1e-3, 0], [2e-3, 100]]"})
    expect_error(replace(kGood, "radius = [0.45e-3, 0.9e-3]", std::string("sieve = ") + bad),
                 {"key 'grains.sieve'", "diameters (m) > 0 increasing"});
  expect_error(replace(kGood, "radius = [0.45e-3, 0.9e-3]", "lognormal = { d50 = 1.35e-3, cu = 1.0 }"),
               {"key 'grains.lognormal.cu'", "(1, 20]"});
  expect_error(replace(kGood, "radius = [0.45e-3, 0.9e-3]", "lognormal = { cu = 2.0 }"),
               {"key 'grains.lognormal.d50'", "median diameter"});
  expect_error(replace(kGood, "radius = [0.45e-3, 0.9e-3]", "lognormal = { d50 = 1e-3, cu = 2.0, d10 = 1 }"),
               {"grains.lognormal.d10"});

  Simulation sim;
  Rng rng(s.seed);
  build_state(s, rng, sim);
  const nlohmann::json info = describe_run(s, sim, StableStep{});
  EXPECT_EQ(info["grains"]["grading"]["passing"], (std::vector<double>{0.0, 0.4, 1.0}));
  EXPECT_NEAR(info["grains"]["measured"]["d60"].get<double>() / info["grains"]["measured"]["d10"].get<double>(),
              info["grains"]["measured"]["cu"].get<double>(), 1e-12);
}
