// Runs with pore water through the run loop (docs/physics.md sections 3-5): checkpoints that carry
// the mesh and continue bit-identically, a restart that keeps, builds or drops the mesh, and
// Skempton's B with the static identity of the walls' stress at rest.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/saved_state.hpp"
#include "engine/core/simulation.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/series.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"
#include "engine_test_support.hpp"
#include "exception_message.hpp"

namespace quicksand {
namespace {

namespace fs = std::filesystem;

constexpr double kKw = 10e6;  // Pa, Table I


fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("quicksand-pore-test-" + name);
  fs::remove_all(p);
  return p;
}

// The dense packing squeezed by servo walls at 8 kPa (so grains move and the water is pressed),
// friction on, with pore water unless `pore` is empty.
std::string pore_scene(const std::string& steps, const std::string& pore = "kw = 10e6") {
  std::string text =
      std::string("[grains]\nfile = \"") + QUICKSAND_TEST_DATA + "/packing5k_2000.txt\"\n" +
      "[walls]\nall = { control = \"servo\", stress = 8.0e3 }\n[run]\nsteps = " + steps +
      "\n[output]\ninterval = 50\n";
  if (!pore.empty()) text += "[pore_water]\n" + pore + "\n";
  return text;
}

RunResult run(const std::string& text, const fs::path& out, std::optional<fs::path> restart = {}) {
  RunOptions o;
  o.out_dir = out;
  o.restart = restart;
  std::ostringstream log;
  return run_scene(parse_scene(text, out.string() + ".toml"), o, log);
}

nlohmann::json run_json(const fs::path& dir) {
  std::ifstream in(dir / "run.json");
  return nlohmann::json::parse(in);
}

// The series' header and last row, split at the commas.
std::vector<std::vector<std::string>> series_ends(const fs::path& dir) {
  std::ifstream in(dir / "series.csv");
  std::string line, header, last;
  std::getline(in, header);
  while (std::getline(in, line)) last = line;
  std::vector<std::vector<std::string>> out(2);
  for (int k = 0; k < 2; ++k) {
    std::stringstream s(k == 0 ? header : last);
    for (std::string field; std::getline(s, field, ',');) out[k].push_back(field);
  }
  return out;
}

double column(const std::vector<std::vector<std::string>>& ends, const std::string& name) {
  const auto at = std::find(ends[0].begin(), ends[0].end(), name);
  EXPECT_NE(at, ends[0].end()) << name;
  return std::stod(ends[1].at(at - ends[0].begin()));
}

// (e) 400 steps straight and 200 + 200 from the checkpoint end bit for bit the same: the checkpoint
// carries the mesh, its partition, V0 and the pore stiffness bound (so the restart picks the same
// dt), and the restart rebuilds the constraint from them rather than re-triangulating. The same
// with the wall cells' water in the layer (the checkpoint records it: a restart asks the same).
void expect_restart_is_bit_identical(const std::string& pore) {
  const fs::path straight = scratch("straight"), first = scratch("first"),
                 second = scratch("second");
  ASSERT_EQ(run(pore_scene("400", pore), straight).outcome, RunOutcome::completed);
  ASSERT_EQ(run(pore_scene("200", pore), first).outcome, RunOutcome::completed);
  ASSERT_EQ(run(pore_scene("200", pore), second, first / "checkpoint.h5").outcome, RunOutcome::completed);
  const SavedState a = read_checkpoint((straight / "checkpoint.h5").string());
  const SavedState b = read_checkpoint((second / "checkpoint.h5").string());
  EXPECT_EQ(b.step, 400);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.grains.id, b.grains.id);
  EXPECT_EQ(a.grains.position, b.grains.position);  // bit for bit
  EXPECT_EQ(a.grains.velocity, b.grains.velocity);
  EXPECT_EQ(a.grains.force, b.grains.force);
  for (int w = 0; w < 6; ++w) EXPECT_EQ(a.box.walls[w].position, b.box.walls[w].position);
  ASSERT_TRUE(a.pore_water && b.pore_water);
  EXPECT_EQ(a.pore_water->mesh.cells, b.pore_water->mesh.cells);
  EXPECT_EQ(a.pore_water->mesh.part, b.pore_water->mesh.part);
  EXPECT_EQ(a.pore_water->mesh.reference_volume, b.pore_water->mesh.reference_volume);
  EXPECT_EQ(a.pore_water->stiffness_over_mass, b.pore_water->stiffness_over_mass);
  ASSERT_TRUE(a.pore_water->layer_reference_volume);  // the default: with the boundary layer
  EXPECT_EQ(a.pore_water->layer_reference_volume, b.pore_water->layer_reference_volume);
  EXPECT_EQ(a.pore_water->kw, 10e6);
  EXPECT_EQ(a.pore_water->cells_per_part, 33.0);

  EXPECT_EQ(run_json(first)["pore_water"]["source"], "built");
  EXPECT_EQ(run_json(second)["pore_water"]["source"], "checkpoint");
  EXPECT_EQ(run_json(second)["pore_water"]["boundary_layer"], true);
  EXPECT_GT(run_json(second)["pore_water"]["layer_reference_volume"].get<double>(), 0.0);
  EXPECT_GT(run_json(first)["pore_water"]["cells"].get<int>(), 8000);  // 12032, or 8759 without the wall cells
  // The series: the water is pressed by the walls, every pore column filled.
  const auto ends = series_ends(second);
  std::string header;
  for (const auto& f : ends[0]) header += (header.empty() ? "" : ",") + f;
  EXPECT_EQ(header, series_header());
  EXPECT_GT(column(ends, "e_pore"), 0.0);
  EXPECT_NE(column(ends, "u_b"), 0.0);
  EXPECT_NE(column(ends, "eps_v_cells"), 0.0);
}

TEST(PoreWater, CheckpointRestartIsBitIdentical) {
  expect_restart_is_bit_identical("kw = 10e6");
  expect_restart_is_bit_identical("kw = 10e6\nwall_cells = \"layer\"");
  const fs::path second = fs::temp_directory_path() / "quicksand-pore-test-second";  // the last one's
  EXPECT_TRUE(read_checkpoint((second / "checkpoint.h5").string()).pore_water->wall_cells_in_layer);
  EXPECT_EQ(run_json(second)["pore_water"]["wall_cells"], "layer");
}

// A dry run's checkpoint gets its mesh at the start of the pore-water run that continues it; a
// continuation must keep the checkpoint's water as built; a scene without [pore_water] drops it.
// A dry scene never triangulates (a stage it does not enable costs nothing), nor does a run that
// continues or drops a checkpoint's mesh: only the run that builds one does, once.
TEST(PoreWater, RestartBuildsKeepsOrDropsTheMesh) {
  const fs::path dry = scratch("dry"), wet = scratch("wet"), changed = scratch("changed"),
                 drained = scratch("drained"), continued = scratch("continued");
  const std::size_t built = pore::pore_meshes_built();
  ASSERT_EQ(run(pore_scene("50", ""), dry).outcome, RunOutcome::completed);
  EXPECT_EQ(pore::pore_meshes_built(), built);
  EXPECT_FALSE(read_checkpoint((dry / "checkpoint.h5").string()).pore_water);
  EXPECT_FALSE(run_json(dry).contains("pore_water"));
  const auto dry_ends = series_ends(dry);
  for (const char* name : {"eps_v_cells", "u_b", "inverted_cells", "e_pore"})
    EXPECT_EQ(column(dry_ends, name), 0.0) << name;

  ASSERT_EQ(run(pore_scene("50"), wet, dry / "checkpoint.h5").outcome, RunOutcome::completed);
  EXPECT_EQ(pore::pore_meshes_built(), built + 1);
  EXPECT_EQ(run_json(wet)["pore_water"]["source"], "built");
  EXPECT_TRUE(read_checkpoint((wet / "checkpoint.h5").string()).pore_water);
  ASSERT_EQ(run(pore_scene("50"), continued, wet / "checkpoint.h5").outcome, RunOutcome::completed);
  EXPECT_EQ(pore::pore_meshes_built(), built + 1);

  try {
    run(pore_scene("50", "kw = 2e7"), changed, wet / "checkpoint.h5");
    ADD_FAILURE() << "a changed Kw was accepted on restart";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'pore_water.kw'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("drainage"), std::string::npos) << e.what();
  }

  // Dropping the boundary layer or moving the wall cells to it: refused, naming both settings.
  const std::pair<const char*, const char*> changes[] = {
      {"boundary_layer = false", "key 'pore_water.boundary_layer': expected the checkpoint's true, got false"},
      {"wall_cells = \"layer\"", "key 'pore_water.wall_cells': expected the checkpoint's \"parts\", got \"layer\""}};
  for (const auto& [keys, message] : changes) {
    const std::string error =
        test::message_of<SceneError>([&] { run(pore_scene("50", keys), changed, wet / "checkpoint.h5"); });
    EXPECT_NE(error.find(message), std::string::npos) << keys << ": " << error;
  }

  ASSERT_EQ(run(pore_scene("50", ""), drained, wet / "checkpoint.h5").outcome,
            RunOutcome::completed);
  EXPECT_FALSE(read_checkpoint((drained / "checkpoint.h5").string()).pore_water);
  EXPECT_EQ(pore::pore_meshes_built(), built + 1);
}

// --- Skempton's B and the static identity ------------------------------------------------------

// The dense packing in six servo walls at `stress` (Pa), run until at rest: walls within 1e-4 of
// their target, kinetic energy below 1e-4 of the elastic, unbalanced force ratio below 1e-3. (The
// skeleton is stiff, so the step's u_b is about 25 Pa: the walls' 0.1% of 5.5 kPa would be a
// fifth of it.)
std::string servo_scene(double stress, const std::string& pore) {
  std::string text = std::string("[grains]\nfile = \"") + QUICKSAND_TEST_DATA +
                     "/packing5k_2000.txt\"\n[walls]\nall = { control = \"servo\", stress = " +
                     std::to_string(stress) +
                     " }\n[run]\nsteps = 400000\nuntil = \"equilibrium\"\n"
                     "equilibrium = { stress_tolerance = 1e-4, kinetic_ratio = 1e-4, unbalanced = "
                     "1e-3 }\n"
                     "[output]\ninterval = 1000\n";
  if (!pore.empty()) text += "[pore_water]\n" + pore + "\n";
  return text;
}

double box_volume(const fs::path& dir) {
  const auto l = run_json(dir)["final"]["box"];
  return l[0].get<double>() * l[1].get<double>() * l[2].get<double>();
}

// The state of a run's checkpoint with its pore water, forces as stored.
Simulation restored(const fs::path& dir) {
  const SavedState saved = read_checkpoint((dir / "checkpoint.h5").string());
  Simulation s;
  restore_with_pore_water(s, saved);
  return s;
}

// At rest, V_box sigma_walls = sum f b + (sum over cells of u V + u_L V_L) I (docs/physics.md section
// 4: the walls' stress is the contacts' plus the whole water's); returns the largest difference of
// the diagonal over p.
double static_identity_error(const Simulation& s) {
  const PoreWaterTerm* water = find_pore_water(s);
  const double v = s.box.volume();
  const Eigen::Matrix3d walls = v * wall_stress(s.box);
  const Eigen::Matrix3d rhs = v * contact_stress(s, true) +
                              water->constraint().pressure_volume_sum() * Eigen::Matrix3d::Identity();
  return (walls - rhs).diagonal().cwiseAbs().maxCoeff() / (v * invariants(wall_stress(s.box)).p);
}

// (f) Skempton's B (docs/physics.md section 5): the dense packing brought to rest at 5 kPa (dry), then a
// 0.5 kPa isotropic step of the servo walls. Dry, it gives the skeleton's bulk modulus
// K = 500 Pa / eps_v; with Kw = 10 MPa the whole water (cells and boundary layer) must take
// Kw / (Kw + K) of the step as u_b, asked within 20%. The hull-only mesh (the paper's) lets the
// water between the hull and the walls drain: its u_b must fall short by more than 20%. Measured:
// K = 1.85e8 Pa (this dense skeleton is stiffer than the water), B expected 0.051; with the layer
// 0.051, hull-only 0.025, the wall cells' water in the layer (wall_cells = "layer") within 20% as
// well. The final wet states at rest also check the static identity of
// docs/physics.md section 4, asked within 1.5e-3 of p (measured 5.4e-4 with the layer, 8.7e-4 hull-only,
// the water's term being 4.6e-3 of p).
TEST(PoreWater, SkemptonsBWithTheBoundaryLayer) {
  const test::SingleThread serial;
  const fs::path rest = scratch("rest"), drained = scratch("drained-step"),
                 layer = scratch("layer-step"), hull = scratch("hull-step"), walls = scratch("walls-step");
  ASSERT_EQ(run(servo_scene(5e3, ""), rest).outcome, RunOutcome::equilibrium);
  const fs::path sample = rest / "checkpoint.h5";
  ASSERT_EQ(run(servo_scene(5.5e3, ""), drained, sample).outcome, RunOutcome::equilibrium);
  ASSERT_EQ(run(servo_scene(5.5e3, "kw = 10e6"), layer, sample).outcome, RunOutcome::equilibrium);
  ASSERT_EQ(run(servo_scene(5.5e3, "kw = 10e6\nboundary_layer = false"), hull, sample).outcome,
            RunOutcome::equilibrium);
  ASSERT_EQ(run(servo_scene(5.5e3, "kw = 10e6\nwall_cells = \"layer\""), walls, sample).outcome,
            RunOutcome::equilibrium);
  const double v0 = box_volume(rest);
  const double k_skeleton = 500.0 / (1.0 - box_volume(drained) / v0);
  const double expected = kKw / (kKw + k_skeleton);
  const double b_layer = run_json(layer)["final"]["pore_water"]["u_b"].get<double>() / 500.0;
  const double b_hull = run_json(hull)["final"]["pore_water"]["u_b"].get<double>() / 500.0;
  const double b_walls = run_json(walls)["final"]["pore_water"]["u_b"].get<double>() / 500.0;
  EXPECT_NEAR(b_layer, expected, 0.2 * expected);
  EXPECT_NEAR(b_walls, expected, 0.2 * expected);  // the wall cells' water in the layer holds too
  EXPECT_LT(b_hull, 0.8 * expected);  // the hull-only mesh fails it
  const double identity_layer = static_identity_error(restored(layer));
  const double identity_hull = static_identity_error(restored(hull));
  const double identity_walls = static_identity_error(restored(walls));
  EXPECT_LT(identity_layer, 1.5e-3);
  EXPECT_LT(identity_hull, 1.5e-3);
  EXPECT_LT(identity_walls, 2e-3);  // measured 1.45e-3: the unbalanced-force criterion (1e-3) bounds it
  std::printf(
      "Skempton: K_skeleton %.3e Pa, B expected %.3f; with the layer %.3f, hull-only %.3f, wall "
      "cells in the layer %.3f; static identity error %.2e (layer), %.2e (hull-only), %.2e (wall "
      "cells) of p\n",
      k_skeleton, expected, b_layer, b_hull, b_walls, identity_layer, identity_hull, identity_walls);
}

}  // namespace
}  // namespace quicksand
