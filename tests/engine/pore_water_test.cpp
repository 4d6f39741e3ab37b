// The pore-water constraint as an engine stage (docs/physics.md section 3): an undamped run conserves
// kinetic + contact + wall + pore energy, the water keeps the volume of a squeezed packing, the
// stable step includes the pore stiffness, the scene keys, and checkpoints that carry the mesh and
// continue bit-identically.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "engine/io/checkpoint.hpp"
#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"
#include "engine/io/series.hpp"
#include "engine/core/saved_state.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

namespace fs = std::filesystem;

constexpr double kKw = 10e6;  // Pa, Table I

// Builds the pore-water term on the prepared grains and evaluates the forces with it.
const PoreWaterTerm& add_pore_water(Simulation& s, double kw, double cells_per_part,
                                bool layer = true) {
  s.force_terms.push_back(PoreWaterTerm::build({kw, cells_per_part, 1, layer}, s.grains, s.box, nullptr));
  s.refresh_forces();
  return *find_pore_water(s);
}

double dt_crit(const Simulation& s) {
  return stable_step(s.grains, s.material, s.force_terms_omega2()).dt_crit;
}

double total_mass(const Grains& g) {
  double m = 0.0;
  for (double im : g.inv_mass) m += 1.0 / im;
  return m;
}

// (a) The undamped (e = 1), frictionless dense packing with random velocities (kinetic energy about
// the stored elastic energy) and the constraint at Kw = 10 MPa, Nc = 33, with the boundary layer,
// z_max moving in at 2 mm/s (4e-5 of the volume over the run, so the layer's pressure works on it):
// the pore forces on the grains and the layer's push on the walls are minus the gradient of E_w,
// so velocity Verlet keeps kinetic + contact + wall + pore energy minus the walls' work within its
// bounded O(dt^2) error. dt = 0.08 dt_crit, dt_crit including the pore stiffness, as for the dry
// packing in conservation_test. Measured: max error 3.3e-5 over 1e4 steps (8.2e-5 with the walls'
// work from the force before each move alone), E_w reaching 5.6% of E(0), the walls' work 1.5 E(0),
// u_L up to 380 Pa.
TEST(PoreWater, UndampedPackingConservesEnergyWithTheWallsWork) {
  const test::SingleThread serial;
  Simulation s;
  test::load_packing(s, test::paper_material(/*mu=*/0.0, /*e=*/1.0), 1.0);
  s.prepare();
  const Energies at_rest = energies(s);
  const PoreWaterTerm& water = add_pore_water(s, kKw, 33);
  s.dt = 0.08 * dt_crit(s);
  const double elastic = at_rest.contact + at_rest.wall;
  test::randomise_velocities(s.grains, std::sqrt(2.0 * elastic / (3.0 * total_mass(s.grains))), 0.0,
                             20240611);
  Wall& top = s.box.walls[kZMax];
  top.control = WallControl::velocity;
  top.velocity = top.inward_speed = 2e-3;
  s.refresh_forces();
  const double e0 = energies(s).total();
  double max_error = 0.0, max_pore = 0.0, max_layer = 0.0;
  for (int k = 0; k < 10000; ++k) {
    s.advance();
    const Energies e = energies(s);
    max_error = std::max(max_error, std::abs(e.total() - s.wall_work - e0) / e0);
    max_pore = std::max(max_pore, e.force_terms);
    max_layer = std::max(max_layer, std::abs(water.constraint().layer_pressure()));
  }
  EXPECT_LT(max_error, 1e-4);
  EXPECT_GT(max_pore, 1e-3 * e0);  // the water does take part in the exchange
  EXPECT_GT(max_layer, 100.0);     // Pa: the layer too
  std::printf(
      "energy error (walls' work included) over 1e4 steps at 0.08 dt_crit (with pore water): max "
      "%.3e; max E_w %.3e of E(0); walls' work %.3e of E(0); max |u_L| %.3e Pa\n",
      max_error, max_pore / e0, s.wall_work / e0, max_layer);
}

// (a') The layer's push on each wall, u_L A_w, is minus the derivative of E_w along the wall's
// outward move (V_box grows by A_w per unit): the box squeezed by 1e-4 of z and the grains
// jiggled, E_w is quadratic in one wall's position (V_box is affine in it), so the central
// difference is exact up to rounding; asked: 1e-6 relative. The push goes into the elastic force
// too: it is static, the servo must balance it.
TEST(PoreWater, LayerPushOnAWallIsMinusTheEnergyGradient) {
  const test::SingleThread serial;
  Simulation s;
  test::load_packing(s, test::paper_material(/*mu=*/0.2, /*e=*/0.2), 1.0);
  s.prepare();
  const std::unique_ptr<PoreWaterTerm> water = PoreWaterTerm::build({kKw, 33, 1}, s.grains, s.box, nullptr);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jiggle(-1e-7, 1e-7);  // m, about 2e-4 R
  for (Vec3& x : s.grains.position) x += Vec3{jiggle(rng), jiggle(rng), jiggle(rng)};
  Box squeezed = s.box;
  squeezed.walls[kZMax].position -= 1e-4 * squeezed.length(2);
  std::vector<Vec3> discarded(s.grains.size());
  auto water_on = [&](Box b) {  // the walls with the water's push alone
    for (Wall& w : b.walls) w.force = w.elastic_force = 0.0;
    water->add_forces(s.grains, b, discarded);
    return b;
  };
  const Box pushed = water_on(squeezed);
  EXPECT_GT(water->constraint().layer_pressure(), 100.0);  // Pa, the squeezed layer
  for (int w = 0; w < Box::kWalls; ++w) {
    const double h = 1e-6 * squeezed.length(Box::axis(w));
    Box out = squeezed, in = squeezed;
    out.walls[w].position += Box::outward(w) * h;
    in.walls[w].position -= Box::outward(w) * h;
    water_on(out);
    const double e_out = water->energy();
    water_on(in);
    const double e_in = water->energy();
    const double force = pushed.walls[w].force;
    EXPECT_NEAR(force, -(e_out - e_in) / (2 * h), 1e-6 * std::abs(force)) << Box::name(w);
    EXPECT_EQ(pushed.walls[w].elastic_force, force) << Box::name(w);
  }
}

// z_max moves inward at `speed` (m/s), z_min stays, the four lateral walls are servo-controlled to
// `lateral` (Pa); runs `steps` steps and watches for a blow-up the way the run loop's guard does.
struct Squeeze {
  double eps_cells = 0.0;  // 1 - sum V / sum V0 at the end
  double max_overlap = 0.0;
  double max_energy_ratio = 0.0;  // E / (E(0) + the walls' work)
  bool finite = true;
};

Squeeze squeeze(Simulation& s, double speed, double lateral, int steps) {
  for (int w = 0; w < 4; ++w) {
    s.box.walls[w].control = WallControl::servo;
    s.box.walls[w].target_stress = lateral;
  }
  s.box.walls[kZMax].control = WallControl::velocity;
  s.box.walls[kZMax].velocity = s.box.walls[kZMax].inward_speed = speed;
  s.box.servo.max_speed = 5.0 * speed;
  const double e0 = energies(s).total();
  Squeeze out;
  for (int k = 0; k < steps && out.finite; ++k) {
    const StepReport r = s.advance();
    out.max_overlap = std::max(out.max_overlap, r.contacts.max_overlap_ratio);
    const double e = energies(s).total();
    out.finite = std::isfinite(e);
    out.max_energy_ratio = std::max(out.max_energy_ratio, e / (e0 + s.wall_work));
  }
  out.eps_cells = -find_pore_water(s)->constraint().volumetric_strain();
  return out;
}

// The packing spread by 1% about its centre, walls too: no grain touches another, so the skeleton
// offers no resistance to a change of volume and only the water can.
void loosened_packing(Simulation& s) {
  test::load_packing(s, test::paper_material(/*mu=*/0.2, /*e=*/0.2), 1.0);
  const Bounds b = s.box.bounds();
  const Vec3 centre = 0.5 * (b.lo + b.hi);
  auto spread = [&](const Vec3& x) { return centre + 1.01 * (x - centre); };
  for (Vec3& x : s.grains.position) x = spread(x);
  s.box = Box::around(spread(b.lo), spread(b.hi));
  s.prepare();
}

double det_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  Eigen::Matrix3d m;
  m << b.x - a.x, c.x - a.x, d.x - a.x,  //
      b.y - a.y, c.y - a.y, d.y - a.y,   //
      b.z - a.z, c.z - a.z, d.z - a.z;
  return m.determinant() / 6.0;
}

// (b) The constraint works. The loosened packing squeezed by z_max at 0.03 m/s (strain rate 1.8/s,
// the paper's inertial number 1e-3) for 20000 steps (0.4% axial strain), the lateral walls servo-
// controlled to zero stress so the sample can keep its volume by bulging: with Kw = 0 the cells
// compact with the wall (measured: eps_v_cells = 4.2e-3), with Kw = 10 MPa they keep their volume
// to within |u| / Kw (measured: 4e-6 at the end, at most 3e-5 on the way). Each part's u is
// -Kw eps_v of that part, eps_v from volumes computed here (Eigen determinants).
// Why not the dense packing: at 5 kPa its skeleton is itself stiffer in compression than the
// water (Skempton's B measured about 0.03 under 8 kPa servo walls), and its dilatancy under shear
// is resisted by p' about as much as by the water (measured ratios 3.5 to 5 with mu = 0.3 to 0.5
// in the paper's undrained triaxial at 0.4 to 0.6% axial strain): the water dominates where the
// skeleton is loose, which is where the paper's liquefaction happens.
TEST(PoreWater, WaterKeepsTheVolumeOfASqueezedPacking) {
  const test::SingleThread serial;
  constexpr double kSpeed = 0.03;
  constexpr int kSteps = 20000;
  Simulation wet, dry;
  loosened_packing(wet);
  loosened_packing(dry);
  const PoreWaterTerm& water = add_pore_water(wet, kKw, 33);
  add_pore_water(dry, 0.0, 33);
  // One dt for both, the default fraction of the stable step with the water.
  wet.dt = dry.dt = Scene{}.dt_safety * dt_crit(wet);
  const Squeeze drained = squeeze(dry, kSpeed, 0.0, kSteps);
  const Squeeze undrained = squeeze(wet, kSpeed, 0.0, kSteps);
  EXPECT_GT(drained.eps_cells, 2e-3);  // the wall did squeeze the cells (0.4% strain)
  EXPECT_LT(std::abs(undrained.eps_cells), 0.1 * drained.eps_cells);

  const pore::PoreConstraint& c = water.constraint();
  const pore::PoreMesh& mesh = c.mesh();
  std::vector<double> v(c.n_parts(), 0.0), v0(c.n_parts(), 0.0);
  const auto& x = wet.grains.position;
  for (std::size_t k = 0; k < mesh.cells.size(); ++k) {
    const pore::Cell& cell = mesh.cells[k];
    v[mesh.part[k]] += det_volume(x[cell[0]], x[cell[1]], x[cell[2]], x[cell[3]]);
    v0[mesh.part[k]] += mesh.reference_volume[k];
  }
  double max_u = 0.0, max_error = 0.0;
  for (std::int32_t p = 0; p < c.n_parts(); ++p) {
    max_u = std::max(max_u, std::abs(c.part_pressure(p)));
    max_error = std::max(max_error, std::abs(c.part_pressure(p) + kKw * (v[p] - v0[p]) / v0[p]));
  }
  EXPECT_GT(max_u, 10.0);              // the parts are under pressure (Pa)...
  EXPECT_LT(max_error, 1e-6 * max_u);  // ...each -Kw eps_v of its own part
  std::printf(
      "squeeze to 0.4%% axial strain: eps_v_cells %.3e with Kw = 0, %.3e with Kw = 10 MPa "
      "(ratio %.0f); parts' max |u| %.3e Pa, max |u + Kw eps_v| %.2e Pa\n",
      drained.eps_cells, undrained.eps_cells, drained.eps_cells / std::abs(undrained.eps_cells),
      max_u, max_error);
}

// (c) The pore stiffness enters the stable step: dt_crit falls below the dry one (hull parts with
// large faces are the stiffest: measured 0.80 of it at Nc = 33, 0.29 at Nc = 3), and the default dt
// (0.3 of it) keeps the dense packing stable under the paper's undrained squeeze (z_max at 0.03
// m/s, lateral walls servo-controlled at the packing's 5 kPa) with both Nc. Measured: at Nc = 3
// that squeeze runs stable at 1.0 of this dt_crit and blows up at 1.3 of it, so the bound is close.
TEST(PoreWater, StableStepIncludesThePoreStiffness) {
  const test::SingleThread serial;
  for (const double nc : {33.0, 3.0}) {
    Simulation s;
    test::load_packing(s, test::paper_material(/*mu=*/0.2, /*e=*/0.2), 1.0);
    s.prepare();
    const double dry = dt_crit(s);
    double stress = 0.0;
    for (int w = 0; w < Box::kWalls; ++w) stress += s.box.stress(w) / Box::kWalls;
    add_pore_water(s, kKw, nc);
    const double wet = dt_crit(s);
    EXPECT_LT(wet, dry) << "Nc = " << nc;
    s.dt = Scene{}.dt_safety * wet;
    const Squeeze r = squeeze(s, 0.03, stress, 4000);
    EXPECT_TRUE(r.finite) << "Nc = " << nc;
    EXPECT_LT(r.max_overlap, 1e-2) << "Nc = " << nc;  // limits.overlap_stop
    EXPECT_LT(r.max_energy_ratio, 2.0) << "Nc = " << nc;
    std::printf(
        "Nc = %.0f: dt_crit %.4e s with pore water, %.4e s dry (ratio %.3f); squeeze at "
        "0.3 of it: max overlap %.2e R, max E / (E0 + wall work) %.3f\n",
        nc, wet, dry, wet / dry, r.max_overlap, r.max_energy_ratio);
  }
}

// (f) The first inverted cell of a run is reported once, with the step and the axial strain: one
// grain of the dense packing reflected through the face opposite it in its first cell turns that
// cell (at least) inside out.
TEST(PoreWater, FirstInvertedCellIsReportedOnce) {
  const test::SingleThread serial;
  Simulation s;
  test::load_packing(s, test::paper_material(/*mu=*/0.2, /*e=*/0.2), 1.0);
  s.prepare();
  const PoreWaterTerm& water = add_pore_water(s, kKw, 33);
  InversionWatch watch(s);
  ASSERT_EQ(water.constraint().inverted_cells(), 0u);
  EXPECT_EQ(watch.check(s), "");
  const pore::Cell& cell = water.constraint().mesh().cells[0];
  const Vec3 a = s.grains.position[cell[1]], b = s.grains.position[cell[2]],
             c = s.grains.position[cell[3]];
  const Vec3 n = cross(b - a, c - a) * (1.0 / norm(cross(b - a, c - a)));
  Vec3& x = s.grains.position[cell[0]];
  x -= (2.0 * dot(x - a, n)) * n;
  s.step = 1234;
  s.refresh_forces();
  const std::size_t inverted = water.constraint().inverted_cells();
  ASSERT_GT(inverted, 0u);
  const std::string warning = watch.check(s);
  EXPECT_NE(warning.find("warning: at step 1234 (axial strain eps_z = 0)"), std::string::npos)
      << warning;
  EXPECT_NE(warning.find(std::to_string(inverted) + " pore cell(s) turned inside out"),
            std::string::npos)
      << warning;
  EXPECT_EQ(watch.check(s), "");  // once
  Simulation dry;
  test::load_packing(dry, test::paper_material(0.2, 0.2), 1.0);
  dry.prepare();
  EXPECT_EQ(InversionWatch(dry).check(dry), "");
}

// --- Scenes -------------------------------------------------------------------------------------

const std::string& kTwoGrains = test::kTwoListedGrains;

std::string error_of(const std::string& text) {
  try {
    parse_scene(text, "bad.toml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::string& table, std::initializer_list<std::string> parts) {
  const std::string msg = error_of(kTwoGrains + table);
  ASSERT_FALSE(msg.empty()) << "no error for:\n" << table;
  for (const auto& p : parts)
    EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
}

// (d) [pore_water] parses with the paper's defaults; absent, there is no pore water; bad values
// name the key, its line and what was expected.
TEST(PoreWater, SceneKeys) {
  EXPECT_FALSE(parse_scene(kTwoGrains, "dry.toml").pore_water);
  const Scene defaults = parse_scene(kTwoGrains + "[pore_water]\n", "wet.toml");
  ASSERT_TRUE(defaults.pore_water);
  EXPECT_EQ(defaults.pore_water->kw, 10e6);
  EXPECT_EQ(defaults.pore_water->cells_per_part, 33.0);
  EXPECT_EQ(defaults.pore_water->seed, 1);
  EXPECT_TRUE(defaults.pore_water->boundary_layer);
  const Scene set = parse_scene(kTwoGrains +
                                    "[pore_water]\nkw = 2e7\ncells_per_part = 3\nseed = 5\nbuild = "
                                    "\"start\"\nboundary_layer = false\n",
                                "wet.toml");
  ASSERT_TRUE(set.pore_water);
  EXPECT_EQ(set.pore_water->kw, 2e7);
  EXPECT_EQ(set.pore_water->cells_per_part, 3.0);
  EXPECT_EQ(set.pore_water->seed, 5);
  EXPECT_FALSE(set.pore_water->boundary_layer);

  expect_error("[pore_water]\nkw = -1\n", {"bad.toml:8:", "key 'pore_water.kw'", ">= 0", "-1"});
  expect_error("[pore_water]\nkw = \"stiff\"\n", {"key 'pore_water.kw'", "bulk modulus"});
  expect_error("[pore_water]\ncells_per_part = 0.5\n",
               {"bad.toml:8:", "key 'pore_water.cells_per_part'", ">= 1"});
  expect_error("[pore_water]\nseed = -1\n", {"key 'pore_water.seed'", "METIS seed"});
  expect_error("[pore_water]\nseed = 1.5\n", {"key 'pore_water.seed'"});
  expect_error("[pore_water]\nseed = 3000000000\n", {"key 'pore_water.seed'", "2147483647"});
  expect_error("[pore_water]\nbuild = \"always\"\n", {"key 'pore_water.build'", "'start'"});
  expect_error("[pore_water]\nboundary_layer = 1\n",
               {"bad.toml:8:", "key 'pore_water.boundary_layer'", "true or false"});
  expect_error("[pore_water]\nkww = 1e7\n", {"bad.toml:8:", "unknown key 'pore_water.kww'", "kw"});
  const std::string not_a_table = error_of("pore_water = 1e7\n" + kTwoGrains);
  EXPECT_NE(not_a_table.find("bad.toml:1:"), std::string::npos) << not_a_table;
  EXPECT_NE(not_a_table.find("key 'pore_water': expected a table"), std::string::npos)
      << not_a_table;
}

// --- Runs and checkpoints -----------------------------------------------------------------------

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
// dt), and the restart rebuilds the constraint from them rather than re-triangulating.
TEST(PoreWater, CheckpointRestartIsBitIdentical) {
  const fs::path straight = scratch("straight"), first = scratch("first"),
                 second = scratch("second");
  ASSERT_EQ(run(pore_scene("400"), straight).outcome, RunOutcome::completed);
  ASSERT_EQ(run(pore_scene("200"), first).outcome, RunOutcome::completed);
  ASSERT_EQ(run(pore_scene("200"), second, first / "checkpoint.h5").outcome, RunOutcome::completed);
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
  EXPECT_GT(run_json(first)["pore_water"]["cells"].get<int>(), 10000);
  // The series: the water is pressed by the walls, every pore column filled.
  const auto ends = series_ends(second);
  std::string header;
  for (const auto& f : ends[0]) header += (header.empty() ? "" : ",") + f;
  EXPECT_EQ(header, series_header());
  EXPECT_GT(column(ends, "e_pore"), 0.0);
  EXPECT_NE(column(ends, "u_b"), 0.0);
  EXPECT_NE(column(ends, "eps_v_cells"), 0.0);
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

  try {
    run(pore_scene("50", "boundary_layer = false"), changed, wet / "checkpoint.h5");
    ADD_FAILURE() << "dropping the boundary layer was accepted on restart";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'pore_water.boundary_layer': expected the "
                                         "checkpoint's true, got false"),
              std::string::npos)
        << e.what();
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
// 0.051, hull-only 0.025. The final wet states at rest also check the static identity of
// docs/physics.md section 4, asked within 1.5e-3 of p (measured 5.4e-4 with the layer, 8.7e-4 hull-only,
// the water's term being 4.6e-3 of p).
TEST(PoreWater, SkemptonsBWithTheBoundaryLayer) {
  const test::SingleThread serial;
  const fs::path rest = scratch("rest"), drained = scratch("drained-step"),
                 layer = scratch("layer-step"), hull = scratch("hull-step");
  ASSERT_EQ(run(servo_scene(5e3, ""), rest).outcome, RunOutcome::equilibrium);
  const fs::path sample = rest / "checkpoint.h5";
  ASSERT_EQ(run(servo_scene(5.5e3, ""), drained, sample).outcome, RunOutcome::equilibrium);
  ASSERT_EQ(run(servo_scene(5.5e3, "kw = 10e6"), layer, sample).outcome, RunOutcome::equilibrium);
  ASSERT_EQ(run(servo_scene(5.5e3, "kw = 10e6\nboundary_layer = false"), hull, sample).outcome,
            RunOutcome::equilibrium);
  const double v0 = box_volume(rest);
  const double k_skeleton = 500.0 / (1.0 - box_volume(drained) / v0);
  const double expected = kKw / (kKw + k_skeleton);
  const double b_layer = run_json(layer)["final"]["pore_water"]["u_b"].get<double>() / 500.0;
  const double b_hull = run_json(hull)["final"]["pore_water"]["u_b"].get<double>() / 500.0;
  EXPECT_NEAR(b_layer, expected, 0.2 * expected);
  EXPECT_LT(b_hull, 0.8 * expected);  // the hull-only mesh fails it
  const double identity_layer = static_identity_error(restored(layer));
  const double identity_hull = static_identity_error(restored(hull));
  EXPECT_LT(identity_layer, 1.5e-3);
  EXPECT_LT(identity_hull, 1.5e-3);
  std::printf(
      "Skempton: K_skeleton %.3e Pa, B expected %.3f; with the layer %.3f, hull-only %.3f; static "
      "identity error %.2e (layer), %.2e (hull-only) of p\n",
      k_skeleton, expected, b_layer, b_hull, identity_layer, identity_hull);
}

}  // namespace
}  // namespace quicksand
