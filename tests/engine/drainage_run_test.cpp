// Drainage in runs (docs/physics.md section 3, "Drainage"): the undrained model's results kept to
// the bit, the water conserved, restarts bit-identical, a large conductivity giving the drained
// response, and the scene's keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/random.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/series.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"
#include "engine/scene/scene_setup.hpp"
#include "exception_message.hpp"
#include "lattice_column.hpp"
#include "oedometer_consolidation.hpp"

namespace quicksand {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("quicksand-drainage-test-" + name);
  fs::remove_all(p);
  return p;
}

// The dense 2000-grain 5 kPa packing in an oedometer (x, y and the bottom fixed), its top wall's
// target raised to 15 kPa from the first step, with pore water on the hull-only mesh at Nc = 33.
std::string column(const std::string& water, std::int64_t steps, double kw = 10e6) {
  std::ostringstream s;
  s << "[grains]\nfile = \"" << QUICKSAND_TEST_DATA << "/packing5k_2000.txt\"\n"
    << "[walls]\nall = { control = \"fixed\" }\nz_max = { control = \"servo\", stress = 15.0e3 }\n"
    << "[run]\nsteps = " << steps << "\ndamping = 2.0e4\n[output]\ninterval = 100\n"
    << "[pore_water]\nkw = " << kw << "\ncells_per_part = 33\nboundary_layer = false\n" << water;
  return s.str();
}

Simulation set_up_column(const std::string& text) {
  const Scene scene = parse_scene(text, "column.toml");
  Simulation s;
  Rng rng(scene.seed);
  set_up(scene, rng, s);
  return s;
}

double settlement(const Simulation& s) { return s.box.reference_length[2] - s.box.length(2); }

// The undrained model is unchanged by drainage's arrival: a conductivity of 0 (the default) runs
// the same code as before it, and its series is the one stored from the build before drainage
// existed (tests/data/undrained_series.csv, tiny_pore.toml's 200 steps), every column to the bit.
TEST(Drainage, UndrainedResultsAreTheStoredOnes) {
  const fs::path out = scratch("undrained");
  std::ifstream scene_file(std::string(QUICKSAND_TEST_DATA) + "/tiny_pore.toml");
  std::stringstream text;
  text << scene_file.rdbuf() << "\n";
  for (const std::string extra : {"", "hydraulic_conductivity = 0.0\n"}) {
    RunOptions o;
    o.out_dir = out;
    o.overwrite = true;
    std::ostringstream log;
    std::string scene_text = text.str();
    scene_text.insert(scene_text.find("cells_per_part = 33\n") + 20, extra);
    ASSERT_EQ(run_scene(parse_scene(scene_text, std::string(QUICKSAND_TEST_DATA) + "/tiny_pore.toml"), o, log).outcome,
              RunOutcome::completed);
    // The series has gained columns since (water, drained, remeshes, water_balance): the stored
    // ones compare to the bit, the new ones hold the undrained water (sum V0, constant), nothing
    // drained, no remesh and a water balance of exactly 0.
    std::ifstream got(out / "series.csv"), want(std::string(QUICKSAND_TEST_DATA) + "/undrained_series.csv");
    std::string a, b, water;
    std::size_t rows = 0;
    while (std::getline(want, b)) {
      ASSERT_TRUE(std::getline(got, a)) << "row " << rows;
      ASSERT_EQ(a.substr(0, b.size() + 1), b + ",") << "row " << rows << " with '" << extra << "'";
      const std::string added = a.substr(b.size() + 1);
      if (rows == 0) EXPECT_EQ(added, "water,drained,remeshes,water_balance");
      else if (rows == 1) water = added;
      else EXPECT_EQ(added, water) << "row " << rows;
      ++rows;
    }
    EXPECT_GT(rows, 2u);
    EXPECT_FALSE(std::getline(got, a));
    EXPECT_EQ(water.substr(water.find(',')), ",0,0,0");
    EXPECT_GT(std::stod(water), 0.0);
  }
}

// Stored water plus drained water is constant to round-off, step by step, while the loaded
// column drains through its top; the water that left is the pressure's fall over Kw, roughly.
TEST(Drainage, WaterIsConservedWhileTheColumnDrains) {
  Simulation s = set_up_column(column("hydraulic_conductivity = 1.0e-3\ndrained = [\"z_max\"]\n", 3000));
  const PoreMeasures start = pore_measures(s);
  ASSERT_GT(start.water, 0.0);
  EXPECT_EQ(start.drained, 0.0);
  double peak = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    s.advance();
    if (k % 100) continue;
    const PoreMeasures m = pore_measures(s);
    EXPECT_NEAR(m.water + m.drained, start.water, 1e-13 * start.water) << "step " << k;
    EXPECT_GE(m.drained, 0.0);
    peak = std::max(peak, m.u_b);
  }
  EXPECT_GT(peak, 10.0);  // the load raised the pressure before it drained
  EXPECT_GT(pore_measures(s).drained, 0.0);
  EXPECT_LT(pore_measures(s).u_b, 0.2 * peak);
}

// A large conductivity drains as fast as the load comes: the column settles as the dry one does
// (within 1% of its settlement, measured 0.7%; the undrained column settles 2.1% less) with no pressure left
// (u_b below 1% of the undrained run's). The servo rings for a few thousand steps after the load:
// the settlements are the means over the last 3000 of 8000 steps.
TEST(Drainage, LargeConductivityGivesTheDrainedResponse) {
  auto run = [](const std::string& water, double kw) {
    Simulation s = set_up_column(column(water, 8000, kw));
    double sum = 0.0;
    int n = 0;
    for (int k = 1; k <= 8000; ++k) {
      s.advance();
      if (k > 5000 && k % 50 == 0) {
        sum += settlement(s);
        ++n;
      }
    }
    return std::pair(sum / n, pore_measures(s).u_b);
  };
  const auto [dry, dry_u] = run("", 0.0);
  const auto [undrained, undrained_u] = run("", 10e6);
  const auto [drained, drained_u] = run("hydraulic_conductivity = 1.0\ndrained = [\"z_max\"]\n", 10e6);
  std::printf("settlement: dry %.6g, undrained %.6g, drained %.6g m; u_b: undrained %.4g, drained %.4g Pa\n", dry,
              undrained, drained, undrained_u, drained_u);
  EXPECT_EQ(dry_u, 0.0);
  EXPECT_GT(undrained_u, 100.0);
  EXPECT_LT(undrained, 0.985 * dry);
  EXPECT_NEAR(drained, dry, 1e-2 * dry);
  EXPECT_LT(std::abs(drained_u), 1e-2 * undrained_u);
}

// A checkpoint holds the flow network, the stored water and the drained total: a continuation is
// the uninterrupted run to the bit, and a scene asking for another conductivity is refused.
TEST(Drainage, RestartIsBitIdenticalAndKeepsTheNetwork) {
  const std::string water = "hydraulic_conductivity = 1.0e-3\ndrained = [\"z_max\"]\n";
  auto run = [](const std::string& text, const fs::path& out, std::optional<fs::path> restart) {
    RunOptions o;
    o.out_dir = out;
    o.restart = restart;
    std::ostringstream log;
    return run_scene(parse_scene(text, "column.toml"), o, log).outcome;
  };
  const fs::path straight = scratch("straight"), first = scratch("first"), second = scratch("second");
  ASSERT_EQ(run(column(water, 600), straight, {}), RunOutcome::completed);
  ASSERT_EQ(run(column(water, 300), first, {}), RunOutcome::completed);
  ASSERT_EQ(run(column(water, 300), second, first / "checkpoint.h5"), RunOutcome::completed);
  const SavedState a = read_checkpoint((straight / "checkpoint.h5").string());
  const SavedState b = read_checkpoint((second / "checkpoint.h5").string());
  EXPECT_EQ(a.grains.position, b.grains.position);
  ASSERT_TRUE(a.pore_water && b.pore_water);
  EXPECT_EQ(a.pore_water->water, b.pore_water->water);
  EXPECT_EQ(a.pore_water->drained, b.pore_water->drained);
  EXPECT_GT(a.pore_water->drained, 0.0);
  EXPECT_EQ(a.pore_water->network.pairs.size(), b.pore_water->network.pairs.size());
  EXPECT_FALSE(a.pore_water->network.outlets.empty());
  const std::string other = column("hydraulic_conductivity = 2.0e-3\ndrained = [\"z_max\"]\n", 300);
  EXPECT_THROW(run(other, scratch("other"), first / "checkpoint.h5"), SceneError);
  const std::string pressed = column("hydraulic_conductivity = 1.0e-3\ndrained = { z_max = 5.0 }\n", 300);
  EXPECT_NE(test::message_of<SceneError>([&] { run(pressed, scratch("pressed"), first / "checkpoint.h5"); })
                .find("key 'pore_water.drained': expected the checkpoint's pressures {\"z_max\":0.0} Pa"),
            std::string::npos);
}

// The lattice column of tests/support/lattice_column.hpp as a packing file.
fs::path write_lattice() {
  const fs::path file = scratch("lattice") / "fcc.txt";
  fs::create_directories(file.parent_path());
  test::write_packing(test::fcc_column(), file);
  return file;
}

// Terzaghi's one-dimensional consolidation: the lattice column in an oedometer (the side and
// bottom walls fixed and sealed, the top a servo wall, drained), loaded from its 39 kPa to 49 kPa
// at once, Kw = 10 MPa, Nc = 8, K = 4.4e-5 m/s, slow enough that the servo's rise and ringing
// (the sealed column's pressure within 1% of its last after about 3000 steps) are over by T_v =
// 0.02 (U against T_v as tests/support/oedometer_consolidation.hpp measures it). Measured: U / U_Terzaghi = 1.032, 1.023, 1.018, 1.009 at T_v = 0.05, 0.2, 0.5, 1: within 5% at
// each, as asked. The whole hull-only mesh, its flat cells along the drained wall parts of their
// own, gave 0.842, 0.934, 0.975 and 0.992 (0.665 and 0.908 at T_v = 0.05 and 0.2 at ten times this
// K, the servo's rise then reaching T_v = 0.07); those cells joined to their neighbours' parts but
// kept in the network's geometry, 0.906 and 0.967: docs/physics.md, "Drainage".
TEST(Drainage, ConsolidationOfALatticeColumnAgainstTerzaghi) {
  const test::Consolidation c =
      test::consolidate(write_lattice(), scratch("terzaghi").string(), 8, 4.4e-5, 110000);
  std::printf("Terzaghi: M = %.4g Pa, c_v = %.4g m^2/s, H = %.4g m\n", c.modulus, c.cv, c.height);
  for (const double tv : {0.05, 0.2, 0.5, 1.0}) {
    const double u = c.degree_at(tv), terzaghi = test::terzaghi_degree(tv);
    std::printf("  T_v = %.2f: U = %.4f, Terzaghi %.4f (ratio %.4f)\n", tv, u, terzaghi, u / terzaghi);
    EXPECT_NEAR(u / terzaghi, 1.0, 0.05) << "T_v = " << tv;
  }
  // The sealed column's pressure holds (its water cannot leave); the drained one's is gone by T_v = 2.
  constexpr int kUb = 9;
  EXPECT_GT(c.sealed.back()[kUb], 20.0);
}

// A constant-head permeameter: the lattice column between fixed walls, water let in at its bottom
// wall at 1 kPa and out at its top at 0 (`drained = { z_min = 1.0e3, z_max = 0.0 }`), every other
// wall sealed. In the steady state (after T_v = c_v t / H^2 of about 4) the water flows through at
// Darcy's rate, Q = (K / gamma_w) A du / H over the hull's cross-section A and height H, in at
// the bottom as fast as out at the top (each within 1%; measured 0.0%), and the stored water
// changes only by the net flow (to 1e-13). The parts' pressures fall with height on a line: the
// least-squares slope is 0.957 of -du / H (held in (0.93, 1)) and no part lies more than 11.1% of
// du off it (held below 12%). With the flat cells along the drained walls parts of their own (the
// mesh before 2026-12-24) the parts there resisted more than the continuum: slope 0.835, 12.2% off
// (those cells joined to their neighbours' parts but kept in the network's geometry: 0.893); a
// network of the faces' summed areas instead of their vector sums, slope 0.70, 21% off.
TEST(Drainage, PermeameterFlowsAtDarcysRate) {
  const fs::path lattice = write_lattice();
  const double head = 1.0e3, conductivity = 4.4e-3;
  const std::string water = "[pore_water]\nkw = 10e6\ncells_per_part = 8\nboundary_layer = false\n"
                            "hydraulic_conductivity = 4.4e-3\ndrained = { z_min = 1.0e3, z_max = 0.0 }\n";
  Simulation s = set_up_column(test::oedometer(lattice, std::nullopt, 1, water));
  const PoreMeasures start = pore_measures(s);
  for (int k = 1; k <= 6000; ++k) {
    s.advance();
    if (k % 500) continue;
    const PoreMeasures m = pore_measures(s);
    EXPECT_NEAR(m.water + m.drained, start.water, 1e-13 * start.water) << "step " << k;
  }
  const pore::PoreConstraint& c = find_pore_water(s)->constraint();
  const pore::FlowNetwork& network = *c.flow_network();
  double in = 0.0, out = 0.0;
  for (const pore::FlowNetwork::Outlet& o : network.outlets) {
    const double leaving = o.conductance * c.part_pressure(o.part) - o.supply;
    (o.supply > 0.0 ? in : out) += o.supply > 0.0 ? -leaving : leaving;
  }
  Vec3 lo = s.grains.position[0], hi = lo;
  for (const Vec3& x : s.grains.position)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], x[a]);
      hi[a] = std::max(hi[a], x[a]);
    }
  const double height = hi.z - lo.z, area = (hi.x - lo.x) * (hi.y - lo.y);
  const double darcy = conductivity / kWaterUnitWeight * area * head / height;
  // Each part's pressure against the height of its centroid.
  const pore::PoreMesh& mesh = c.mesh();
  std::vector<double> z(static_cast<std::size_t>(mesh.n_parts), 0.0), volume(z.size(), 0.0);
  for (std::size_t cell = 0; cell < mesh.cells.size(); ++cell) {
    const auto& v = mesh.cells[cell];
    const auto p = static_cast<std::size_t>(mesh.part[cell]);
    const double centre = 0.25 * (s.grains.position[v[0]].z + s.grains.position[v[1]].z +
                                  s.grains.position[v[2]].z + s.grains.position[v[3]].z);
    z[p] += mesh.reference_volume[cell] * centre;
    volume[p] += mesh.reference_volume[cell];
  }
  double sz = 0, su = 0, szz = 0, szu = 0;
  const double n = static_cast<double>(z.size());
  for (std::size_t p = 0; p < z.size(); ++p) {
    z[p] /= volume[p];
    const double u = c.part_pressure(static_cast<std::int32_t>(p));
    sz += z[p], su += u, szz += z[p] * z[p], szu += z[p] * u;
  }
  const double slope = (n * szu - sz * su) / (n * szz - sz * sz), offset = (su - slope * sz) / n;
  double worst = 0.0;
  for (std::size_t p = 0; p < z.size(); ++p)
    worst = std::max(worst, std::abs(c.part_pressure(static_cast<std::int32_t>(p)) - (offset + slope * z[p])));
  std::printf("permeameter: in %.5g, out %.5g, Darcy %.5g m^3/s; slope %.5g of -du/H, worst %.4g of du\n", in, out,
              darcy, slope / (-head / height), worst / head);
  EXPECT_NEAR(out / darcy, 1.0, 0.01);
  EXPECT_NEAR(in / darcy, 1.0, 0.01);
  EXPECT_GT(slope / (-head / height), 0.93);
  EXPECT_LT(slope / (-head / height), 1.0);
  EXPECT_LT(worst, 0.12 * head);
}

TEST(Drainage, BadKeysAreNamed) {
  auto message = [](const std::string& water, const std::string& layer = "boundary_layer = false\n") {
    const std::string text = std::string("[grains]\ncount = 10\nradius = [0.45e-3, 0.9e-3]\nsolid_fraction = 0.3\n") +
                             "[run]\nsteps = 10\n[pore_water]\n" + layer + water;
    return test::message_of<SceneError>([&] { parse_scene(text, "bad.toml"); });
  };
  EXPECT_NE(message("hydraulic_conductivity = -1.0\n").find("key 'pore_water.hydraulic_conductivity': expected a hydraulic conductivity >= 0"),
            std::string::npos);
  EXPECT_NE(message("hydraulic_conductivity = 1e-3\ndrained = [\"top\"]\n").find("key 'pore_water.drained': expected an array of wall names"),
            std::string::npos);
  EXPECT_NE(message("drained = [\"z_max\"]\n").find("no drained walls while hydraulic_conductivity is 0"), std::string::npos);
  EXPECT_NE(message("hydraulic_conductivity = 1e-3\ndrained = { top = 1.0 }\n").find("key 'pore_water.drained': expected an array of wall names"),
            std::string::npos);
  EXPECT_NE(message("hydraulic_conductivity = 1e-3\ndrained = { z_min = \"high\" }\n").find("expected a pressure in Pa for 'z_min'"),
            std::string::npos);
  EXPECT_NE(message("hydraulic_conductivity = 1e-3\ndrained = 1.0\n").find("or a table of them with each one's pressure in Pa"),
            std::string::npos);
  EXPECT_NE(message("hydraulic_conductivity = 1e-3\ndrained = [\"z_max\"]\n", "").find("boundary_layer = false beside it"),
            std::string::npos);
  EXPECT_NE(message("kw = 0.0\nhydraulic_conductivity = 1e-3\n").find("0 with kw = 0"), std::string::npos)
      << message("kw = 0.0\nhydraulic_conductivity = 1e-3\n");
}

}  // namespace
}  // namespace quicksand
