// The pore-water constraint as a force term of the engine (docs/physics.md section 3): an undamped
// run conserves kinetic + contact + wall + pore energy, the layer pushes the walls as the energy's
// gradient, the water keeps the volume of a squeezed packing, the stable step includes the pore
// stiffness, and the first inverted cell is reported once. The scene keys are in
// pore_water_scene_test.cpp, runs and checkpoints in pore_water_run_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"
#include "engine_test_support.hpp"
#include "tetra_volume.hpp"

namespace quicksand {
namespace {

constexpr double kKw = 10e6;  // Pa, Table I

// Builds the pore-water term on the prepared grains and evaluates the forces with it.
const PoreWaterTerm& add_pore_water(Simulation& s, double kw, double cells_per_part,
                                bool layer = true, bool wall_cells_in_layer = false) {
  s.force_terms.push_back(
      PoreWaterTerm::build({kw, cells_per_part, 1, layer, wall_cells_in_layer}, s.grains, s.box, nullptr));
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
// The same with the wall cells' water in the layer (wall_cells = "layer"): measured 5.2e-5.
TEST(PoreWater, UndampedPackingConservesEnergyWithTheWallsWork) {
  for (const bool wall_cells_in_layer : {false, true}) {
  SCOPED_TRACE(wall_cells_in_layer ? "wall cells in the layer" : "wall cells in parts");
  const test::SingleThread serial;
  Simulation s;
  test::load_packing(s, test::paper_material(/*mu=*/0.0, /*e=*/1.0), 1.0);
  s.prepare();
  const Energies at_rest = energies(s);
  const PoreWaterTerm& water = add_pore_water(s, kKw, 33, true, wall_cells_in_layer);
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
    water->add_forces(s.grains, b, discarded, s.threaded_from, 0.0);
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
  out.eps_cells = -find_pore_water(s)->constraint().relative_volume_change();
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
    v[mesh.part[k]] += test::det_volume(x, cell);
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

// The wet step's stiffest modes are the flat cells between the grains on a wall (docs/stability.md,
// bench/pore_stiffness_profile): with them left to the boundary layer (wall_cells = "layer"),
// dt_crit with pore water is within 5% of the dry one for Nc = 33 and 10 (measured 0.999 and 0.998;
// with them in parts 0.80 and 0.42), every wall cell has three corners on one wall's grains, and
// the squeezed packing stays stable at the new limit itself (1.0 dt_crit, not 0.3).
TEST(PoreWater, WallCellsInTheLayerLiftTheWetStep) {
  const test::SingleThread serial;
  for (const double nc : {33.0, 10.0}) {
    SCOPED_TRACE(nc);
    Simulation s, in_parts;
    for (Simulation* each : {&s, &in_parts}) {
      test::load_packing(*each, test::paper_material(/*mu=*/0.2, /*e=*/0.2), 1.0);
      each->prepare();
    }
    const double dry = dt_crit(s);
    double stress = 0.0;
    for (int w = 0; w < Box::kWalls; ++w) stress += s.box.stress(w) / Box::kWalls;
    const PoreWaterTerm& water = add_pore_water(s, kKw, nc, true, true);
    add_pore_water(in_parts, kKw, nc, true, false);
    const double wet = dt_crit(s), wet_in_parts = dt_crit(in_parts);
    EXPECT_GT(wet, 0.95 * dry);
    EXPECT_LT(wet_in_parts, 0.9 * dry);
    const std::size_t left_out = find_pore_water(in_parts)->constraint().n_cells() - water.constraint().n_cells();
    EXPECT_GT(left_out, 0u);
    // Guard: the kept cells against the rule that chose them (the dt above is the independent part).
    for (const pore::Cell& c : water.constraint().mesh().cells)
      for (int w = 0; w < Box::kWalls; ++w) {
        int on_wall = 0;
        for (const std::int32_t g : c) on_wall += s.box.gap(w, s.grains.position[g]) < kWallTouch * s.grains.radius[g];
        EXPECT_LT(on_wall, 3) << "a kept cell with three corners on wall " << Box::name(w);
      }
    s.dt = wet;
    const Squeeze r = squeeze(s, 0.03, stress, 4000);
    EXPECT_TRUE(r.finite);
    EXPECT_LT(r.max_overlap, 1e-2);
    EXPECT_LT(r.max_energy_ratio, 1.05);  // measured 0.918: damped, the energy stays below what came in
    std::printf("Nc = %.0f, wall cells in the layer: %zu cells left out, dt_crit %.4e s (%.3f of the dry "
                "one; %.3f with them in parts); squeeze at 1.0 dt_crit: max overlap %.2e R, max E / (E0 + "
                "wall work) %.4f\n",
                nc, left_out, wet, wet / dry, wet_in_parts / dry, r.max_overlap, r.max_energy_ratio);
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

}  // namespace
}  // namespace quicksand
