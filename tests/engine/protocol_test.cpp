// The pieces of the triaxial protocol (docs/physics.md section 5) on tiny scenes: strain-rate walls and
// their ramp, the inertial number's rate, the axial-strain stop, the triaxial scene's checks and
// its damped compression, the compressed-sample check of --from, and series.h5.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "engine/io/checkpoint.hpp"
#include "engine/io/hdf5_file.hpp"
#include "engine/core/measure.hpp"
#include "engine/scene/scene_setup.hpp"
#include "engine/io/series.hpp"
#include "engine/protocol/triaxial.hpp"
#include "engine_test_support.hpp"
#include "exception_message.hpp"
#include "scene_error.hpp"

namespace quicksand {
namespace {

namespace fs = std::filesystem;
using test::set_up;

// One grain of radius 0.5 mm in a 1 cm box: the walls never touch it.
const std::string kOneGrain = R"(
[grains]
list = [[0.005, 0.005, 0.005, 0.5e-3]]
[box]
size = [0.01, 0.01, 0.01]
[walls]
x = { control = "servo", stress = 5.0e3 }
y = { control = "servo", stress = 5.0e3 }
z = { control = "velocity", strain_rate = 2.0, ramp_strain = 1.0e-4 }
[run]
steps = 100000
until = "axial_strain"
axial_strain = 0.002
)";

// Both z walls share the axis' rate: 2 /s over 1 cm is 0.02 m/s, half of it each.
// The ramp is linear and covers ramp_strain (1e-4) in 2 ramp_strain / rate = 1e-4 s; after it the
// walls run at full speed. Tolerance: one step's worth of speed and strain.
TEST(Protocol, StrainRateWallsRampUpLinearly) {
  const Scene scene = parse_scene(kOneGrain, "one-grain.toml");
  Simulation s = set_up(scene);
  const double full = 2.0 * 0.01 / 2.0;
  EXPECT_DOUBLE_EQ(s.box.walls[kZMax].velocity, full);
  EXPECT_DOUBLE_EQ(s.box.walls[kZMin].velocity, full);
  const double ramp_time = 2.0 * 1e-4 / 2.0;
  while (s.time < 0.5 * ramp_time) s.advance();
  EXPECT_NEAR(s.box.walls[kZMax].inward_speed, full * s.time / ramp_time, full * s.dt / ramp_time);
  while (s.time < ramp_time) s.advance();
  const double ramp_strain = axial_strain(s.box);
  EXPECT_NEAR(ramp_strain, 1e-4, 2.0 * 2.0 * s.dt);  // rate x dt of strain per step, both walls
  for (int k = 0; k < 10; ++k) s.advance();
  EXPECT_DOUBLE_EQ(s.box.walls[kZMax].inward_speed, full);
}

// rate = I / (R_mean sqrt(rho / p0)), p0 the servo target: 1e-3 / (0.5e-3 sqrt(3000 / 5000)).
TEST(Protocol, InertialNumberGivesTheStrainRate) {
  std::string text = kOneGrain;
  text.replace(text.find("strain_rate = 2.0"), 17, "inertial_number = 1.0e-3");
  const Simulation s = set_up(parse_scene(text, "one-grain.toml"));
  // I = 1e-3 for a grain of radius 0.5 mm, density 3000 kg/m^3 at 5 kPa: 2.5819889 /s by hand (the
  // mean radius, not the diameter, in I = rate R sqrt(rho / p)); each z wall moves at half the
  // rate times the 1 cm box.
  EXPECT_NEAR(s.box.walls[kZMax].velocity, 2.5819889 * 0.01 / 2.0, 1e-8);
}

// The run stops at the first step whose axial strain reaches the target, and says so.
TEST(Protocol, RunStopsAtTheAxialStrain) {
  const fs::path dir = fs::temp_directory_path() / "quicksand-protocol-stop";
  RunOptions options;
  options.out_dir = dir;
  options.overwrite = true;
  std::ostringstream log;
  const Scene scene = parse_scene(kOneGrain, "one-grain.toml");
  const RunResult r = run_scene(scene, options, log);
  EXPECT_EQ(r.outcome, RunOutcome::axial_strain) << r.message;
  const auto rows = read_series_csv(dir / "series.csv");
  const double eps = rows.back()[2];
  EXPECT_GE(eps, 0.002);
  EXPECT_LT(eps, 0.002 + 2.0 * 2.0 * 1e-6);  // less than one step of strain past it (dt < 1e-6 s)

  // series.h5 holds the same rows, one dataset per column with its unit.
  hdf5::silence_hdf5();
  const std::string h5 = (dir / "series.h5").string();
  hdf5::Handle file(H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  ASSERT_TRUE(file.ok());
  hdf5::Reader<CheckpointError> reader{h5, file};
  const auto eps_z = reader.doubles("series/eps_z", static_cast<long long>(rows.size()));
  for (std::size_t k = 0; k < rows.size(); ++k) EXPECT_NEAR(eps_z[k], rows[k][2], 1e-11 * std::abs(rows[k][2]) + 1e-300);
  EXPECT_EQ(reader.text("series/p_eff/unit"), "Pa");

  // run.json's final strain rates come from the walls' speeds: the z walls at 2 /s of the
  // reference length, over the present one; the x and y walls, servo walls with no grain to
  // touch, at their speed cap inwards.
  const nlohmann::json info = nlohmann::json::parse(std::ifstream(dir / "run.json"));
  const auto& rates = info["final"]["strain_rate"];
  const double lz = info["final"]["box"][2].get<double>();
  EXPECT_NEAR(rates[2].get<double>(), 2.0 * 0.01 / lz, 1e-9);
  EXPECT_GT(rates[0].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(info["final"]["volumetric_strain_rate"].get<double>(),
                   rates[0].get<double>() + rates[1].get<double>() + rates[2].get<double>());
}

std::string error_of(const std::string& text) { return test::scene_error(text); }

const std::string kTriaxial = test::kTenGrainTriaxial + "axial_strain = 0.01\n";

TEST(Protocol, TriaxialSceneIsChecked) {
  const Scene ok = parse_scene(kTriaxial, "s.toml");
  ASSERT_TRUE(ok.triaxial.has_value());
  const StageScenes stages = stage_scenes(ok);
  EXPECT_EQ(stages.compression.material.mu, 0.2);
  EXPECT_TRUE(stages.compression.until.is(StopCondition::Kind::equilibrium));
  EXPECT_EQ(stages.shear.walls[kZMax].control, WallControl::velocity);
  EXPECT_EQ(stages.shear.walls[kZMax].inertial_number, 1e-3);
  EXPECT_EQ(stages.shear.walls[kXMin].stress, 5e3);
  EXPECT_TRUE(stages.shear.until.is(StopCondition::Kind::axial_strain));
  EXPECT_EQ(stages.shear.until.axial_strain, 0.01);
  // The compression is affine unless the scene asks for the walls method; the shear never is.
  EXPECT_TRUE(stages.compression.affine);
  EXPECT_FALSE(stages.shear.affine);
  std::string walls = kTriaxial;
  walls.insert(walls.find("[shear]"), "method = \"walls\"\n");
  EXPECT_FALSE(stage_scenes(parse_scene(walls, "s.toml")).compression.affine);
  walls.replace(walls.find("\"walls\""), 7, "\"grow\"");
  EXPECT_NE(error_of(walls).find("key 'compression.method': expected one of 'affine', 'walls'"), std::string::npos)
      << error_of(walls);

  EXPECT_NE(error_of(kTriaxial + "[walls]\nall = { control = \"fixed\" }\n").find("expected no [walls] table"), std::string::npos);
  EXPECT_NE(error_of(kTriaxial + "[run]\nsteps = 5\n").find("key 'run.steps'"), std::string::npos);
  EXPECT_NE(error_of(kTriaxial.substr(0, kTriaxial.find("[shear]"))).find("needs both [compression] and [shear]"),
            std::string::npos);
  std::string both = kTriaxial;
  both.replace(both.find("axial_strain = 0.01"), 19, "strain_rate = 1.0\ninertial_number = 1e-3");
  EXPECT_NE(error_of(both).find("key 'shear.strain_rate'"), std::string::npos);
  std::string wall = kOneGrain;
  wall.replace(wall.find("strain_rate = 2.0"), 17, "strain_rate = 2.0, velocity = 1.0");
  EXPECT_NE(error_of(wall).find("exactly one of 'velocity'"), std::string::npos);
}

// Constant-volume walls keep the box's reference volume while z is strained: on every step to
// round-off (1e-13 relative; a rate-based update would drift by its truncation error, 1e-7 here),
// both lateral axes stretched alike, the x walls moving out as z closes.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

TEST(Protocol, ConstantVolumeWallsKeepTheBoxVolume) {
  std::string text = replaced(kOneGrain, "x = { control = \"servo\", stress = 5.0e3 }", "x = { control = \"constant_volume\" }");
  text = replaced(text, "y = { control = \"servo\", stress = 5.0e3 }", "y = { control = \"constant_volume\" }");
  Simulation s = set_up(parse_scene(text, "one-grain.toml"));
  const double v0 = s.box.volume();
  ASSERT_EQ(v0, s.box.reference_volume());
  double worst = 0.0;
  while (axial_strain(s.box) < 0.002) {
    s.advance();
    worst = std::max(worst, std::abs(s.box.volume() / v0 - 1.0));
  }
  EXPECT_LT(worst, 1e-13);
  EXPECT_NEAR(s.box.length(0), s.box.length(1), 1e-15 * s.box.length(0));
  // l_x = l_y = l0 / sqrt(l_z / l0): the lateral strain is half the axial one, of opposite sign.
  EXPECT_NEAR(s.box.length(0), 0.01 / std::sqrt(s.box.length(2) / 0.01), 1e-13);
  EXPECT_LT(s.box.walls[kXMax].inward_speed, 0.0);
  EXPECT_EQ(s.box.walls[kXMin].inward_speed, s.box.walls[kXMax].inward_speed);
}

// [shear] lateral = "constant_volume" puts the lateral walls under it, keeping the confining stress
// as the inertial number's p0 (the same strain rate as the servo shear's); one such wall alone, a
// bad value, or pore water beside it are refused by name.
TEST(Protocol, ConstantVolumeShearIsChecked) {
  std::string cv = kTriaxial + "lateral = \"constant_volume\"\n";
  const StageScenes stages = stage_scenes(parse_scene(cv, "s.toml"));
  for (int w : {kXMin, kXMax, kYMin, kYMax}) {
    EXPECT_EQ(stages.shear.walls[w].control, WallControl::constant_volume) << w;
    EXPECT_EQ(stages.shear.walls[w].stress, 5e3);
  }
  EXPECT_EQ(stages.shear.walls[kZMax].control, WallControl::velocity);
  const Simulation servo = set_up(stage_scenes(parse_scene(kTriaxial, "s.toml")).shear);
  const Simulation held = set_up(stages.shear);
  EXPECT_GT(held.box.walls[kZMax].velocity, 0.0);
  EXPECT_EQ(held.box.walls[kZMax].velocity, servo.box.walls[kZMax].velocity);
  EXPECT_NE(error_of(kTriaxial + "lateral = \"volume\"\n").find("key 'shear.lateral': expected one of 'constant_volume', 'servo'"),
            std::string::npos) << error_of(kTriaxial + "lateral = \"volume\"\n");
  const std::string wet = cv + "[pore_water]\nkw = 1.0e7\n";
  EXPECT_NE(error_of(wet).find("expected no [pore_water] table"), std::string::npos) << error_of(wet);
  const std::string one_wall =
      replaced(kOneGrain, "x = { control = \"servo\", stress = 5.0e3 }",
               "x_min = { control = \"constant_volume\" }\nx_max = { control = \"servo\", stress = 5.0e3 }");
  EXPECT_NE(error_of(one_wall).find("key 'walls.x_max': expected control = \"constant_volume\" here too"),
            std::string::npos) << error_of(one_wall);
}

// [compression] damping settles the compressed sample; the shear is never damped, so a triaxial
// [run] refuses it.
TEST(Protocol, OnlyTheCompressionIsDamped) {
  std::string damped = kTriaxial;
  damped.replace(damped.find("steps = 1000"), 12, "steps = 1000\ndamping = 500.0");
  const StageScenes stages = stage_scenes(parse_scene(damped, "s.toml"));
  EXPECT_EQ(stages.compression.damping, 500.0);
  EXPECT_EQ(stages.shear.damping, 0.0);
  EXPECT_NE(error_of(kTriaxial + "[run]\ndamping = 5.0\n").find("key 'run.damping'"), std::string::npos);
  damped.replace(damped.find("500.0"), 5, "-1.0");
  EXPECT_NE(error_of(damped).find("key 'compression.damping'"), std::string::npos);
  const std::string plain = "[grains]\ncount = 10\nradius = [0.45e-3, 0.9e-3]\nsolid_fraction = 0.3\n"
                            "[run]\nsteps = 10\ndamping = 20.0\n";
  EXPECT_EQ(parse_scene(plain, "p.toml").damping, 20.0);
}

// --from must shear the sample the scene describes: each property of the sample that differs
// (seed, grains, mu0, stress, damping, the affine compression) is named with both values.
TEST(Protocol, CompressedSampleMustMatchTheScene) {
  const fs::path dir = fs::temp_directory_path() / "quicksand-protocol-from";
  fs::create_directories(dir);
  const nlohmann::json matching = nlohmann::json::parse(R"({"outcome": {"status": "equilibrium"},
      "seed": 1, "grains": {"count": 10, "radius": [0.00045, 0.0009], "solid_fraction": 0.3,
      "density": 3000.0}, "material": {"mu": 0.2}, "walls": {"z_max": {"target_stress": 5000.0},
      "affine": true}, "run": {"damping": 0.0}})");
  const Scene scene = parse_scene(kTriaxial, "s.toml");
  std::ofstream(dir / "run.json") << matching;
  EXPECT_EQ(compressed_sample(scene, dir), dir / "checkpoint.h5");
  const std::pair<const char*, std::string> changes[] = {
      {"/seed", "key 'seed': expected the compressed sample's 2"},
      {"/grains/count", "key 'grains.count': expected the compressed sample's 2"},
      {"/grains/radius/1", "key 'grains.radius (largest)': expected the compressed sample's 2"},
      {"/grains/solid_fraction", "key 'grains.solid_fraction': expected the compressed sample's 2"},
      {"/grains/density", "key 'grains.density': expected the compressed sample's 2"},
      {"/material/mu", "key 'compression.mu': expected the compressed sample's 2"},
      {"/walls/z_max/target_stress", "key 'compression.stress': expected the compressed sample's 2"},
      {"/run/damping", "key 'compression.damping': expected the compressed sample's 2"}};
  for (const auto& [pointer, message] : changes) {
    nlohmann::json changed = matching;
    changed[nlohmann::json::json_pointer(pointer)] = 2.0;
    std::ofstream(dir / "run.json") << changed;
    const std::string error = test::message_of<SceneError>([&] { compressed_sample(scene, dir); });
    EXPECT_NE(error.find(message), std::string::npos) << pointer << ": " << error;
  }
  nlohmann::json absent = matching;
  absent["grains"].erase("density");
  std::ofstream(dir / "run.json") << absent;
  const std::string no_density = test::message_of<SceneError>([&] { compressed_sample(scene, dir); });
  EXPECT_NE(no_density.find("key 'grains.density': expected the compressed sample's (absent)"), std::string::npos)
      << no_density;
  nlohmann::json walls_method = matching;
  walls_method["walls"]["affine"] = false;
  std::ofstream(dir / "run.json") << walls_method;
  const std::string method = test::message_of<SceneError>([&] { compressed_sample(scene, dir); });
  EXPECT_NE(method.find("key 'compression.method': expected the compressed sample's walls"), std::string::npos)
      << method;
  nlohmann::json unfinished = matching;
  unfinished["outcome"]["status"] = "completed";
  std::ofstream(dir / "run.json") << unfinished;
  EXPECT_THROW(compressed_sample(scene, dir), RunDirectoryError);
}

// A shear stopped after its first checkpoint and continued from it (--restart DIR/checkpoint.h5)
// still names the compressed sample it shears in run.json, as the uninterrupted run does: not the
// checkpoint it continued (reliability.kill_triaxial met it when its last kill fell after one).
TEST(Protocol, AContinuedShearNamesTheSampleItShears) {
  const fs::path dir = fs::temp_directory_path() / "quicksand-protocol-continued-shear";
  fs::remove_all(dir);
  std::ifstream in(std::string(QUICKSAND_TEST_DATA) + "/tiny_triaxial.toml");
  std::stringstream text;
  text << in.rdbuf();
  const Scene scene = parse_scene(text.str() + "checkpoint_interval = 200\n", "tiny.toml");  // in [output]
  const test::SingleThread serial;
  RunOptions o;
  o.out_dir = dir;
  o.outputs.callback = [](Simulation&) { return false; };  // stops the shear, resumable, at its first call
  o.outputs.callback_interval = 200;
  std::ostringstream log;
  ASSERT_EQ(run_triaxial(scene, o, std::nullopt, log).outcome, RunOutcome::stopped) << log.str();
  ASSERT_TRUE(fs::exists(dir / "checkpoint.h5"));
  RunOptions again;
  again.out_dir = dir;
  again.restart = dir / "checkpoint.h5";
  const RunResult r = run_triaxial(scene, again, std::nullopt, log);
  ASSERT_EQ(r.outcome, RunOutcome::axial_strain) << r.message;
  const nlohmann::json info = nlohmann::json::parse(std::ifstream(dir / "run.json"));
  EXPECT_EQ(info["triaxial"]["compressed_sample"], fs::absolute(dir / "compression" / "checkpoint.h5").lexically_normal().string());
  EXPECT_NE(log.str().find("from " + (dir / "checkpoint.h5").string()), std::string::npos) << log.str();
}

}  // namespace
}  // namespace quicksand
