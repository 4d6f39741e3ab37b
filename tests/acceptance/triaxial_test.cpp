// The acceptance of the triaxial protocol (docs/physics.md section 5) on the quick scenes of
// scenes/quick/ (2000 grains), for three seeds each: the paper's results must not hang on one lucky
// sample. Each seed's loose sample is compressed once and sheared three times (undrained Kw = 10 MPa,
// Kw = 0, and at constant volume without water), as the studies do with `--from`. Thresholds are
// the where it gives one; the values measured on this machine are in the comments and in
// docs/results.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "engine/io/checkpoint.hpp"
#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/io/series.hpp"
#include "engine/core/saved_state.hpp"
#include "engine/protocol/triaxial.hpp"
#include "tetra_volume.hpp"

namespace quicksand {
namespace {

namespace fs = std::filesystem;

enum Column { kEpsZ = 2, kEpsV = 3, kEpsVCells = 4, kP = 5, kQ = 6, kPEff = 7, kUB = 9, kCn = 10,
              kSigmaXMin = 17, kSigmaZMax = 22 };

struct Series {
  std::vector<SeriesRow> rows;
  std::vector<double> column(Column c) const {
    std::vector<double> v;
    for (const SeriesRow& r : rows) v.push_back(r[c]);
    return v;
  }
};

Scene quick_scene(const std::string& name, std::uint64_t seed) {
  Scene s = load_scene(std::string(QUICKSAND_SCENES) + "/quick/" + name + ".toml");
  s.seed = seed;
  return s;
}

// Runs a quick triaxial scene into a fresh directory; `from` shears that run's sample.
Series shear(const std::string& name, std::uint64_t seed, const fs::path& dir,
             const std::optional<fs::path>& from = std::nullopt) {
  RunOptions options;
  options.out_dir = dir;
  options.overwrite = true;
  std::ostringstream log;
  const RunResult r = run_triaxial(quick_scene(name, seed), options, from, log);
  EXPECT_EQ(r.outcome, RunOutcome::axial_strain) << r.message << "\n" << log.str();
  return {read_series_csv(dir / "series.csv")};
}

fs::path run_dir(const std::string& name, std::uint64_t seed) {
  return fs::temp_directory_path() / "quicksand-triaxial-test" / (name + "-" + std::to_string(seed));
}

// At the end of the isotropic compression (at rest), Christoffersen's stress with the wall contacts
// included equals the walls' stress: each normal component and p within 2% (measured: < 0.5%);
// and it equals the boundary's tensor (the walls' contact forces where they act), every component
// off-diagonal ones included, within 1% of p (the average-stress theorem holds at rest only).
void expect_stress_matches_walls(const fs::path& checkpoint) {
  const SavedState saved = read_checkpoint(checkpoint.string());
  Simulation s;
  restore(s, saved);
  const Eigen::Matrix3d effective = contact_stress(s, true), walls = wall_stress(s.box);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(effective(a, a), walls(a, a), 0.02 * walls(a, a)) << "axis " << a << " of " << checkpoint;
  const double p = invariants(walls).p;
  EXPECT_NEAR(invariants(effective).p, p, 0.02 * p);
  const Eigen::Matrix3d boundary = boundary_stress(s);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(effective(r, c), boundary(r, c), 0.01 * p) << "component " << r << c << " of " << checkpoint;
}

// The compressed sample carries its stress evenly (docs/physics.md section 4, "Homogeneity"). Two
// things move the central cube's p' off the whole sample's at 2000 grains: the band along the flat
// walls, whose half-empty first layer carries less stress parallel to the wall (the band outside
// the windows, half the box's volume here, carries 0.84-0.94 of the whole sample's p' on eleven
// quick samples, loose and dense), and the few hundred grains' own scatter. On eight loose seeds
// the ratio came out 0.95-1.28 (mean 1.10), the central cube over the windows' mean 0.89-1.10
// (docs/results.md, "Homogeneous samples"). So the interior is held to 15% of its windows, the
// band must carry less than the interior (0.75-1), and the ratio to 25%; the walls-driven
// compression's arching gives 0.41-0.50 and fails all three.
void expect_homogeneous(const fs::path& checkpoint) {
  const SavedState saved = read_checkpoint(checkpoint.string());
  Simulation s;
  restore(s, saved);
  const Homogeneity h = homogeneity(s);
  EXPECT_NEAR(h.centre / h.window_mean(), 1.0, 0.15) << checkpoint;
  EXPECT_GT(h.band_ratio(), 0.75) << checkpoint;
  EXPECT_LT(h.band_ratio(), 1.0) << checkpoint;
  EXPECT_NEAR(h.centre_ratio(), 1.0, 0.25) << checkpoint;
  std::printf("%s: central p' %.3f of the whole sample's, %.3f of the windows'; band %.3f; windows spread %.3f\n",
              checkpoint.c_str(), h.centre_ratio(), h.centre / h.window_mean(), h.band_ratio(), h.window_spread());
}

// The cells' volumetric strain the run reports, 1 - sum V / sum V0, against the cells' volumes
// computed here from the checkpoint's grain centres (Eigen determinants), and against minus the
// V0-weighted mean pore pressure over Kw (u_P = -Kw (V_P - V0_P) / V0_P; a guard: the model's
// definition). Both to rounding, 1e-9 relative.
void expect_cells_follow_the_water(const fs::path& checkpoint, double kw) {
  const SavedState saved = read_checkpoint(checkpoint.string());
  ASSERT_TRUE(saved.pore_water.has_value());
  Simulation s;
  restore_with_pore_water(s, saved);
  const pore::PoreConstraint& water = find_pore_water(s)->constraint();
  double volume = 0.0, reference = 0.0;
  for (std::size_t c = 0; c < water.mesh().cells.size(); ++c) {
    volume += test::det_volume(s.grains.position, water.mesh().cells[c]);
    reference += water.mesh().reference_volume[c];
  }
  const double eps_cells = pore_measures(s).eps_v_cells;  // compression positive
  EXPECT_NEAR(eps_cells, 1.0 - volume / reference, 1e-9 * std::abs(eps_cells) + 1e-15);
  double weighted = 0.0;
  for (std::int32_t p = 0; p < water.n_parts(); ++p)
    weighted += water.part_pressure(p) * water.part_reference_volume(p);
  EXPECT_NEAR(eps_cells, weighted / reference / kw, 1e-9 * std::abs(eps_cells) + 1e-15);
}

// The shear starts from the compressed sample's state: each wall's stress in its first row within
// 1% of p of the compression's last (measured 0.2-0.6% on seed 1: the grains next to a wall flow
// a little slower than it). The affine compression's grain velocities are relative to the
// stretch; carried into the shear as they were, the walls' dashpots jumped by 4-7% of p.
void expect_shear_starts_at_rest(const fs::path& dir) {
  const std::vector<SeriesRow> compression = read_series_csv(dir / "compression" / "series.csv");
  const std::vector<SeriesRow> shear = read_series_csv(dir / "series.csv");
  ASSERT_FALSE(compression.empty());
  ASSERT_FALSE(shear.empty());
  const SeriesRow &end = compression.back(), &start = shear.front();
  EXPECT_EQ(end[0], start[0]);  // the same step
  for (int c = kSigmaXMin; c <= kSigmaZMax; ++c)
    EXPECT_NEAR(start[c], end[c], 0.01 * end[kP]) << "column " << c << " of " << dir;
}

class Seeded : public testing::TestWithParam<int> {};

// Loose (mu0 = 0.2), Kw = 10 MPa, Nc = 33: by eps_z = 1% p' falls below 1% of its peak (measured
// on the affine samples: to 0.02% of it or less; 6.0-6.6% with the hull-only mesh and the
// walls-driven samples, when the bound was 10%), u_b reaches 95% of the total mean stress
// (1.02-1.03), Cn falls below a fifth of its start (to 0.01-0.02 of it); the sample's volumetric strain stays below 1e-3, from the cells
// (5.2-5.3e-4: u of about 5 kPa over 10 MPa) and from the walls (5.2e-4: the boundary layer's
// water holds the band between the mesh's hull and the walls; without it 1.9-2.9e-3). The same
// sample with Kw = 0 does not liquefy: p' stays above half its start and u_b below 5% of p (it is
// zero: no water stiffness, no pressure), and it contracts (below).
TEST_P(Seeded, LooseSampleLiquefiesUndrainedButNotDrained) {
  const int seed = GetParam();
  const fs::path loose_dir = run_dir("loose", seed);
  const Series loose = shear("loose", seed, loose_dir);
  ASSERT_GT(loose.rows.size(), 10u);
  EXPECT_GE(loose.rows.back()[kEpsZ], 0.01);
  const auto p_eff = loose.column(kPEff), p = loose.column(kP), u_b = loose.column(kUB),
             cn = loose.column(kCn), eps_cells = loose.column(kEpsVCells);
  const double peak = *std::max_element(p_eff.begin(), p_eff.end());
  EXPECT_LT(*std::min_element(p_eff.begin(), p_eff.end()), 0.01 * peak);
  const auto eps_box = loose.column(kEpsV);
  double u_ratio = 0.0, eps_cells_max = 0.0, eps_box_max = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    u_ratio = std::max(u_ratio, u_b[k] / p[k]);
    eps_cells_max = std::max(eps_cells_max, std::abs(eps_cells[k]));
    eps_box_max = std::max(eps_box_max, std::abs(eps_box[k]));
  }
  EXPECT_GT(u_ratio, 0.95);
  EXPECT_LT(*std::min_element(cn.begin(), cn.end()), 0.2 * cn.front());
  EXPECT_LT(eps_cells_max, 1e-3);
  EXPECT_LT(eps_box_max, 1e-3);
  expect_stress_matches_walls(loose_dir / "compression" / "checkpoint.h5");
  expect_homogeneous(loose_dir / "compression" / "checkpoint.h5");
  expect_shear_starts_at_rest(loose_dir);
  expect_cells_follow_the_water(loose_dir / "checkpoint.h5", 10e6);

  const Series drained = shear("drained", seed, run_dir("drained", seed), loose_dir);
  const auto d_p_eff = drained.column(kPEff), d_p = drained.column(kP), d_u = drained.column(kUB);
  // Drained (Kw = 0) the water carries nothing, so the skeleton carries the walls' stress: u_b is
  // exactly 0 and p' within 5% of p on every row (measured at most 2.8-3.0% on seeds 1-3, the
  // shear's dynamics), and p' never falls more than 10% below its start (the lateral walls hold
  // 5 kPa, lagging behind it in a softening episode: p' 3.3% below its start on seed 2 at
  // eps_z = 0.53%, a lateral wall at 4.58 kPa; a liquefying sample loses all of it).
  EXPECT_GT(*std::min_element(d_p_eff.begin(), d_p_eff.end()), 0.90 * d_p_eff.front());
  for (std::size_t k = 0; k < d_p.size(); ++k) {
    EXPECT_EQ(d_u[k], 0.0) << "row " << k;
    EXPECT_NEAR(d_p_eff[k], d_p[k], 0.05 * d_p[k]) << "row " << k;
  }
  // Drained, the loose sample contracts (the paper's Fig. 8 at Kw = 0) and carries a frictional
  // q/p': by eps_z = 1% the box's eps_v above 2e-3 (measured 6.9e-3 to 1.0e-2 on seeds 1-3) and
  // q/p between 0.2 and 1 (0.35-0.55). A sample still held by the water would lose q, one that
  // dilated would fail the first.
  const SeriesRow& d_end = drained.rows.back();
  EXPECT_GE(d_end[kEpsZ], 0.01);
  EXPECT_GT(d_end[kEpsV], 2e-3);
  EXPECT_GT(d_end[kQ], 0.2 * d_end[kP]);
  EXPECT_LT(d_end[kQ], 1.0 * d_end[kP]);

  // At constant volume (no water, the lateral walls keeping the box's volume: the undrained
  // shortcut) the same sample liquefies too: p' below 1% of its peak (measured 0.003-0.004% by
  // eps_z = 0.012-0.017%), Cn below a fifth of its start (0.022-0.033 from 3.6-3.8), the lateral
  // walls' stress below 1% of the 5 kPa (0), while the box keeps its volume on every row to 1e-12
  // (6.7e-16) and no water pressure exists (u_b exactly 0).
  const Series cv = shear("constant_volume", seed, run_dir("constant_volume", seed), loose_dir);
  const auto cv_p_eff = cv.column(kPEff), cv_cn = cv.column(kCn);
  EXPECT_LT(*std::min_element(cv_p_eff.begin(), cv_p_eff.end()),
            0.01 * *std::max_element(cv_p_eff.begin(), cv_p_eff.end()));
  EXPECT_LT(*std::min_element(cv_cn.begin(), cv_cn.end()), 0.2 * cv_cn.front());
  for (std::size_t k = 0; k < cv.rows.size(); ++k) {
    EXPECT_LT(std::abs(cv.rows[k][kEpsV]), 1e-12) << "row " << k;
    EXPECT_EQ(cv.rows[k][kUB], 0.0) << "row " << k;
  }
  EXPECT_LT(cv.rows.back()[kSigmaXMin], 0.01 * 5e3);
  EXPECT_GE(cv.rows.back()[kEpsZ], 0.01);
}

// Dense (mu0 = 0), Kw = 10 MPa: the sample dilates against the water, whose suction pulls the
// grains together, and it hardens many times over (the paper's Figs. 11-12): by eps_z = 1% p' at
// least 5 times its start and q at least 5 times the start's p' (measured 11.5-14.3 and 14-18
// times), and u_b below -0.5 p (-0.95 to -1.0 p). A drained or a sign-flipped water fails each.
TEST_P(Seeded, DenseSampleHardens) {
  const int seed = GetParam();
  const fs::path dir = run_dir("dense", seed);
  const Series dense = shear("dense", seed, dir);
  ASSERT_GT(dense.rows.size(), 10u);
  EXPECT_GE(dense.rows.back()[kEpsZ], 0.01);
  const auto p_eff = dense.column(kPEff);
  const SeriesRow& end = dense.rows.back();
  EXPECT_GT(p_eff.back(), 5.0 * p_eff.front());
  EXPECT_GT(end[kQ], 5.0 * p_eff.front());
  EXPECT_LT(end[kUB], -0.5 * end[kP]);
  expect_stress_matches_walls(dir / "compression" / "checkpoint.h5");
  expect_homogeneous(dir / "compression" / "checkpoint.h5");
  expect_shear_starts_at_rest(dir);
}

INSTANTIATE_TEST_SUITE_P(Triaxial, Seeded, testing::Values(1, 2, 3));

}  // namespace
}  // namespace quicksand
