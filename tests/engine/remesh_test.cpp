// Remeshing the pore water (docs/physics.md section 3, "Remeshing"): the water conserved through a
// hundred remeshes of a sheared sample, a uniform pressure kept across each, and in runs: a
// threshold that never fires leaves the results of a fixed mesh to the bit, a restart through
// remeshes is bit-identical, and the series and run.json count them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "engine/core/pore_water_term.hpp"
#include "engine/core/simulation.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

namespace fs = std::filesystem;

// The packing's grains in the corner cube of 0.45 of its side (about 200 grains), in a box
// around them: small enough for a hundred remeshes in a second or two.
Simulation corner_sample() {
  Simulation full;
  test::load_packing(full, test::paper_material(0.2, 0.2), 0.3);
  const double side = 0.45 * full.box.length(0);
  Simulation s;
  s.material = full.material;
  for (std::size_t i = 0; i < full.grains.size(); ++i) {
    const Vec3 x = full.grains.position[i];
    if (x.x < side && x.y < side && x.z < side)
      s.grains.add(full.grains.id[i], x, full.grains.radius[i], test::kDensity);
  }
  s.box = Box::around({0.0, 0.0, 0.0}, {side + 1e-3, side + 1e-3, side + 1e-3});
  s.dt = full.dt;
  s.skin = full.skin;
  s.prepare();
  return s;
}

// The forces at the current positions; with drainage the water flows for `dt`.
void evaluate(Simulation& s, double dt = 0.0) {
  std::vector<Vec3> forces(s.grains.size());
  s.force_terms[0]->add_forces(s.grains, s.box, forces, kThreadedFrom, dt);
}

PoreWaterTerm& pore_water_of(Simulation& s) {
  return dynamic_cast<PoreWaterTerm&>(*s.force_terms[0]);
}

// sum over the parts and the layer of u V0 (Pa m^3).
double excess_water(Simulation& s) {
  const pore::PoreConstraint& c = pore_water_of(s).constraint();
  double sum = c.layer_pressure() * c.layer_reference_volume();
  for (std::int32_t p = 0; p < c.n_parts(); ++p)
    sum += c.part_pressure(p) * c.part_reference_volume(p);
  return sum;
}

// A uniform squeeze of 2% of the volume puts every part and the layer at about 200 kPa; then 100
// rounds of a pure shear of 0.2% (x stretched, z shortened, grains and walls) with a jiggle of a
// hundredth of a radius, each remeshed (22% of strain in all). The water the parts and the layer
// store stays the first mesh's to 1e-12 (the series' water_balance), and every new part's
// pressure lies within the old parts' range (to 1e-3 of it). The same with the water flowing
// between the parts (K = 1e-3 m/s, 10 us of flow a round): the flow network is rebuilt on each new
// mesh.
TEST(Remesh, WaterIsConservedThroughAHundredRemeshesOfAShearedSample) {
  for (const double conductivity : {0.0, 1e-3}) {
    SCOPED_TRACE("K = " + std::to_string(conductivity));
    Simulation s = corner_sample();
    ASSERT_GT(s.grains.size(), 150u);
    PoreWaterSpec spec{10e6, 12, 1};
    spec.hydraulic_conductivity = conductivity;
    s.force_terms.push_back(PoreWaterTerm::build(spec, s.grains, s.box, nullptr));
    const double middle = 0.5 * s.box.length(0);  // the box is [0, side + 1 mm]^3
    const Vec3 centre{middle, middle, middle};
    // Grains and walls stretched about the centre by (sx, sy, sz).
    auto stretch = [&](double sx, double sy, double sz) {
      for (Vec3& x : s.grains.position)
        x = {centre.x + (x.x - centre.x) * sx, centre.y + (x.y - centre.y) * sy,
             centre.z + (x.z - centre.z) * sz};
      for (int w = 0; w < Box::kWalls; ++w) {
        const double by = Box::axis(w) == 0 ? sx : (Box::axis(w) == 1 ? sy : sz);
        s.box.walls[w].position = middle + (s.box.walls[w].position - middle) * by;
      }
    };
    const double squeeze = 1.0 - 2e-2 / 3.0;
    stretch(squeeze, squeeze, squeeze);
    evaluate(s);
    const double water = pore_measures(s).water;
    std::mt19937_64 rng(3);
    std::normal_distribution<double> jiggle(0.0, 5e-6);
    std::size_t remeshed_with_inverted = 0;
    for (int round = 1; round <= 100; ++round) {
      stretch(1.002, 1.0, 1.0 / 1.002);
      for (Vec3& x : s.grains.position) x += Vec3{jiggle(rng), jiggle(rng), jiggle(rng)};
      evaluate(s, conductivity > 0.0 ? 1e-5 : 0.0);
      evaluate(s);  // the state the remesh reads, without another flow
      const PoreMeasures before = pore_measures(s);
      remeshed_with_inverted += before.inverted_cells > 0;
      const double before_excess = excess_water(s);
      const pore::PoreConstraint& old = pore_water_of(s).constraint();
      double lowest = old.layer_pressure(), highest = lowest;
      for (std::int32_t p = 0; p < old.n_parts(); ++p) {
        lowest = std::min(lowest, old.part_pressure(p));
        highest = std::max(highest, old.part_pressure(p));
      }
      s.force_terms[0] = pore_water_of(s).remeshed(s.grains, s.box, round, nullptr);
      const PoreMeasures after = pore_measures(s);
      ASSERT_EQ(after.remeshes, static_cast<std::size_t>(round));
      ASSERT_EQ(pore_water_of(s).constraint().drains(), conductivity > 0.0);
      EXPECT_EQ(after.inverted_cells, 0u) << "round " << round;  // a fresh Delaunay mesh
      EXPECT_NEAR(after.water, before.water, 1e-14 * water) << "round " << round;
      EXPECT_EQ(after.drained, before.drained);
      EXPECT_LT(std::abs(after.water_balance), 1e-12) << "round " << round;
      const pore::PoreConstraint& fresh = pore_water_of(s).constraint();
      // An inverted old cell weighs in negatively, so a mean may pass the range by a hair
      // (measured: up to 3.2e-4 of the range).
      const double slack = 1e-3 * (highest - lowest) + 1e-6 * std::abs(before.u_b);
      for (std::int32_t p = 0; p < fresh.n_parts(); ++p) {
        EXPECT_GE(fresh.part_pressure(p), lowest - slack) << "round " << round << " part " << p;
        EXPECT_LE(fresh.part_pressure(p), highest + slack) << "round " << round << " part " << p;
      }
      if (conductivity > 0.0) continue;
      EXPECT_NEAR(after.water, water, 1e-12 * water) << "round " << round;
      // Undrained, a new part's pressure is a V0-weighted mean of the old ones it covers, so
      // sum u V0 (Kw times the water less the box) is kept, while u_b = sum u V / V_box =
      // (sum u V0 - sum u^2 V0 / Kw) / V_box moves with the spread the cells that change parts
      // mix (measured: -0.04% to +0.7% under this jiggle of a hundredth of a radius a round).
      EXPECT_NEAR(excess_water(s), before_excess, 1e-9 * before_excess) << "round " << round;
      EXPECT_NEAR(after.u_b, before.u_b, 0.01 * before.u_b) << "round " << round;
    }
    EXPECT_GT(remeshed_with_inverted, 50u);  // the shear did fold the old meshes
    EXPECT_GT(pore_measures(s).u_b, 5e3);
    if (conductivity > 0.0) {  // the water did flow: the parts' water is no longer their V0
      const pore::PoreConstraint& c = pore_water_of(s).constraint();
      double moved = 0.0;
      for (std::int32_t p = 0; p < c.n_parts(); ++p)
        moved += std::abs(c.water(p) - c.part_reference_volume(p));
      EXPECT_GT(moved, 1e-6 * water);
    }
  }
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("quicksand-remesh-test-" + name);
  fs::remove_all(p);
  return p;
}

// The packing squeezed along z at 10 /s under servo side walls, undrained, checked every 10 steps:
// the first meshes fold within tens of steps (the flat cells between grains at rest).
std::string sheared_scene(int steps, const std::string& remesh) {
  return std::string("[grains]\nfile = \"") + QUICKSAND_TEST_DATA + "/packing5k_2000.txt\"\n" +
         "[walls]\nall = { control = \"servo\", stress = 5.0e3 }\nz = { control = \"velocity\", "
         "strain_rate = 10.0 }\n" +
         "[run]\nsteps = " + std::to_string(steps) + "\n[pore_water]\nkw = 10e6\n" + remesh +
         "[output]\ninterval = 10\n[limits]\ncheck_interval = 10\n";
}

void run(const std::string& text, const fs::path& out, std::optional<fs::path> restart = {}) {
  const test::SingleThread serial;
  RunOptions o;
  o.out_dir = out;
  o.restart = restart;
  std::ostringstream log;
  ASSERT_EQ(run_scene(parse_scene(text, out.string() + ".toml"), o, log).outcome,
            RunOutcome::completed)
      << log.str();
}

std::string file_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json run_json(const fs::path& dir) {
  return nlohmann::json::parse(file_text(dir / "run.json"));
}

// remesh_inverted = 1 can never fire: the run is the fixed mesh's, series and checkpoint to the
// bit.
TEST(Remesh, AThresholdThatNeverFiresKeepsTheFixedMeshResults) {
  const fs::path fixed = scratch("fixed"), never = scratch("never");
  run(sheared_scene(200, ""), fixed);
  run(sheared_scene(200, "remesh_inverted = 1\n"), never);
  EXPECT_EQ(file_text(fixed / "series.csv"), file_text(never / "series.csv"));
  const SavedState a = read_checkpoint((fixed / "checkpoint.h5").string());
  const SavedState b = read_checkpoint((never / "checkpoint.h5").string());
  EXPECT_EQ(a.grains.position, b.grains.position);
  EXPECT_EQ(a.pore_water->mesh.cells, b.pore_water->mesh.cells);
  EXPECT_TRUE(b.pore_water->remesh_steps.empty());
  EXPECT_TRUE(run_json(never)["pore_water"]["remesh"].is_null());
  EXPECT_EQ(run_json(never)["pore_water"]["remesh_inverted"], 1.0);
}

// 100 steps straight, and 20 + 80 and 10 + 90 continued from the checkpoint (the remeshes fall at
// steps 10 and 30: the second split restarts from the remesh's own step): the same final state to
// the bit, mesh, partition, V0, history and series included.
TEST(Remesh, ARestartThroughRemeshesIsBitIdentical) {
  const std::string remesh = "remesh_inverted = 0\n";
  const fs::path straight = scratch("straight");
  run(sheared_scene(100, remesh), straight);
  const SavedState a = read_checkpoint((straight / "checkpoint.h5").string());
  ASSERT_TRUE(a.pore_water);
  ASSERT_GE(a.pore_water->remesh_steps.size(), 2u);
  EXPECT_EQ(a.pore_water->remesh_steps[0], 10);
  EXPECT_EQ(run_json(straight)["pore_water"]["remesh"]["count"], a.pore_water->remesh_steps.size());
  EXPECT_EQ(run_json(straight)["final"]["pore_water"]["remeshes"],
            a.pore_water->remesh_steps.size());
  for (const int split : {20, 10}) {
    SCOPED_TRACE("restart at step " + std::to_string(split));
    const fs::path second = scratch("second");
    run(sheared_scene(split, remesh), second);
    run(sheared_scene(100, remesh), second, second / "checkpoint.h5");  // the stage continues
    const SavedState b = read_checkpoint((second / "checkpoint.h5").string());
    EXPECT_EQ(b.step, 100);
    EXPECT_EQ(a.dt, b.dt);
    EXPECT_EQ(a.grains.position, b.grains.position);
    EXPECT_EQ(a.grains.velocity, b.grains.velocity);
    EXPECT_EQ(a.grains.force, b.grains.force);
    EXPECT_EQ(a.pore_water->mesh.cells, b.pore_water->mesh.cells);
    EXPECT_EQ(a.pore_water->mesh.part, b.pore_water->mesh.part);
    EXPECT_EQ(a.pore_water->mesh.reference_volume, b.pore_water->mesh.reference_volume);
    EXPECT_EQ(a.pore_water->layer_reference_volume, b.pore_water->layer_reference_volume);
    EXPECT_EQ(a.pore_water->remesh_steps, b.pore_water->remesh_steps);
    EXPECT_EQ(a.pore_water->inverted_at_build, b.pore_water->inverted_at_build);
    EXPECT_EQ(a.pore_water->initial_water, b.pore_water->initial_water);
    EXPECT_EQ(a.pore_water->stiffness_over_mass, b.pore_water->stiffness_over_mass);
    EXPECT_EQ(file_text(straight / "series.csv"), file_text(second / "series.csv"));
  }
}

// dt stays through remeshes; a run at dt = dt_crit stops, resumable, at the first remesh whose mesh
// is stiffer (here at step 10), storing the new mesh's bound, so that its continuation, at the
// scene's dt_safety, picks dt from the new mesh.
TEST(Remesh, ARunThatTheNewMeshMakesUnstableStops) {
  const fs::path first = scratch("limit");
  run(sheared_scene(20, "remesh_inverted = 0\n"), first);
  const double dt_crit = run_json(first)["run"]["dt_crit"].get<double>();
  const double dt = run_json(first)["run"]["dt"].get<double>();
  EXPECT_EQ(read_checkpoint((first / "checkpoint.h5").string()).dt, dt);  // kept through the remesh
  std::string scene = sheared_scene(100, "remesh_inverted = 0\n");
  std::ostringstream at_limit;
  at_limit.precision(17);
  at_limit << "\ndt = " << dt_crit << "\n";
  scene.insert(scene.find("\n[pore_water]"), at_limit.str());
  const fs::path out = scratch("unstable");
  const test::SingleThread serial;
  RunOptions o;
  o.out_dir = out;
  std::ostringstream log;
  const RunResult r = run_scene(parse_scene(scene, out.string() + ".toml"), o, log);
  ASSERT_EQ(r.outcome, RunOutcome::stopped) << log.str();
  EXPECT_NE(r.message.find("the pore mesh rebuilt at step 10 is stiffer: its stability limit dt_crit = "),
            std::string::npos)
      << r.message;
  EXPECT_NE(r.message.find("resume with --restart"), std::string::npos) << r.message;
  const SavedState stopped = read_checkpoint((out / "checkpoint.h5").string());
  EXPECT_EQ(stopped.step, 10);
  const SavedState before = read_checkpoint((first / "checkpoint.h5").string());
  EXPECT_GT(stopped.pore_water->stiffness_over_mass, before.pore_water->stiffness_over_mass);
  run(sheared_scene(100, "remesh_inverted = 0\n"), out, out / "checkpoint.h5");
  EXPECT_LT(read_checkpoint((out / "checkpoint.h5").string()).dt, dt);
}

}  // namespace
}  // namespace quicksand
