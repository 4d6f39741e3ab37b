// The constraint on whole meshes: forces as the energy's gradient, pressures per part, aggregates,
// determinism across thread counts, and the stiffness bound.
#include <gtest/gtest.h>
#include <omp.h>

// GCC 12's AVX-512 intrinsics (-march=native) trip -Wmaybe-uninitialized on their own '__Y = __Y'
// once Eigen's eigensolver is inlined here (GCC bug 105593): silenced for the headers alone.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>
#pragma GCC diagnostic pop
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "engine/pore/pore_constraint.hpp"
#include "pore_test_support.hpp"

namespace quicksand::pore {
namespace {

using test::det_volume;

// box_volume matters only to a constraint with a boundary layer; threaded_from 0 threads any size.
std::vector<Vec3> pore_forces(PoreConstraint& pc, const std::vector<Vec3>& x,
                              double box_volume = 0.0, std::size_t threaded_from = 4096) {
  std::vector<Vec3> f(x.size());
  pc.add_forces(x, box_volume, f, threaded_from);
  return f;
}

TEST(PoreConstraint, ForcesAreMinusTheEnergyGradient) {
  const std::vector<Vec3> x0 = test::random_points(300, 0.05, 7);
  const double kw = 1.0e7;
  for (const double nc : {1.0, 8.0}) {
    const PoreMesh mesh = build_pore_mesh(x0, nc, 1, nullptr);
    PoreConstraint pc(mesh, kw, x0.size());
    const std::vector<Vec3> x = test::jiggled(x0, 0.01, 11);
    const std::vector<Vec3> f = pore_forces(pc, x);
    // E is quadratic in any one coordinate (each V_P is affine in it), so the central difference is
    // exact up to rounding, ~1e-16 E / h = 1e-10 of the force here; asked: 1e-6 relative to the
    // grain's largest force component.
    const double h = 1e-6;
    for (std::size_t g = 0; g < x.size(); g += 29) {
      const double largest = std::max({std::abs(f[g].x), std::abs(f[g].y), std::abs(f[g].z)});
      ASSERT_GT(largest, 0.0) << "grain " << g;
      for (int axis = 0; axis < 3; ++axis) {
        std::vector<Vec3> plus = x, minus = x;
        plus[g][axis] += h;
        minus[g][axis] -= h;
        const double de =
            (test::pore_energy(mesh, plus, kw) - test::pore_energy(mesh, minus, kw)) / (2 * h);
        EXPECT_NEAR(f[g][axis], -de, 1e-6 * largest)
            << "Nc " << nc << " grain " << g << " axis " << axis;
      }
    }
  }
}

// The unit cube's points in a box 0.05 wider on every side, its volume 1.1^3 at the reference.
constexpr double kBoxVolume = 1.1 * 1.1 * 1.1;

// With the boundary layer, E = sum_P E_P + E_L, V_L = V_box - sum V_P: the grains' forces are minus
// its gradient (hull grains feel u_P - u_L on their hull faces) and u_L = -dE/dV_box, the push per
// unit area on the walls. E is quadratic in any one coordinate and in V_box (V_L is affine in
// each), so the central differences are exact up to rounding: asked 1e-6 relative, as above.
TEST(PoreConstraint, BoundaryLayerForcesAreMinusTheEnergyGradient) {
  const std::vector<Vec3> x0 = test::random_points(300, 0.05, 7);
  const double kw = 1.0e7;
  const PoreMesh mesh = build_pore_mesh(x0, 8, 1, nullptr);
  const double v0_layer = PoreConstraint::boundary_layer_volume(mesh, kBoxVolume);
  PoreConstraint pc(mesh, kw, x0.size(), v0_layer);
  ASSERT_TRUE(pc.has_boundary_layer());
  EXPECT_EQ(pc.layer_reference_volume(), v0_layer);
  // At the reference the layer is summed as its V0_L was: exactly no pressure, no force.
  const std::vector<Vec3> at_rest = pore_forces(pc, x0, kBoxVolume);
  EXPECT_TRUE(
      std::all_of(at_rest.begin(), at_rest.end(), [](const Vec3& f) { return f == Vec3{}; }));
  EXPECT_EQ(pc.layer_pressure(), 0.0);
  EXPECT_EQ(pc.energy(), 0.0);

  const std::vector<Vec3> x = test::jiggled(x0, 0.01, 11);
  const double box = 0.997 * kBoxVolume;
  const std::vector<Vec3> f = pore_forces(pc, x, box);
  auto energy = [&](const std::vector<Vec3>& y, double v) {
    return test::pore_energy(mesh, y, kw) + test::layer_energy(mesh, y, kw, v, v0_layer);
  };
  const double h = 1e-6;
  int hull_grains = 0;
  for (std::size_t g = 0; g < x.size(); g += 7) {
    const double largest = std::max({std::abs(f[g].x), std::abs(f[g].y), std::abs(f[g].z)});
    ASSERT_GT(largest, 0.0) << "grain " << g;
    bool on_hull = false;
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<Vec3> plus = x, minus = x;
      plus[g][axis] += h;
      minus[g][axis] -= h;
      EXPECT_NEAR(f[g][axis], -(energy(plus, box) - energy(minus, box)) / (2 * h), 1e-6 * largest)
          << "grain " << g << " axis " << axis;
      on_hull = on_hull || test::layer_energy(mesh, plus, kw, box, v0_layer) !=
                               test::layer_energy(mesh, minus, kw, box, v0_layer);
    }
    hull_grains += on_hull;
  }
  EXPECT_GT(hull_grains, 2);  // the layer's forces were among those checked
  const double hv = 1e-6 * box;
  const double u_layer = -(energy(x, box + hv) - energy(x, box - hv)) / (2 * hv);
  EXPECT_NEAR(pc.layer_pressure(), u_layer, 1e-6 * std::abs(u_layer));
  double cells = 0.0, uv = 0.0;
  const std::vector<double> v = test::part_volumes(mesh, x);
  for (std::int32_t p = 0; p < mesh.n_parts; ++p) {
    cells += v[p];
    uv += pc.part_pressure(p) * pc.part_volume(p);
  }
  // u_L = -Kw (V_L - V0_L) / V0_L; the volume sums differ by rounding only (1e-12 relative).
  EXPECT_NEAR(pc.layer_volume(), box - cells, 1e-12 * box);
  EXPECT_NEAR(pc.layer_pressure(), -kw * (box - cells - v0_layer) / v0_layer,
              1e-9 * std::abs(pc.layer_pressure()));
  EXPECT_NEAR(pc.energy(), energy(x, box), 1e-9 * pc.energy());
  EXPECT_NEAR(pc.pressure_volume_sum(), uv + pc.layer_pressure() * pc.layer_volume(),
              1e-12 * std::abs(pc.layer_pressure()) * box);
}

// Points and box squeezed together by 1% in volume: every part and the layer take the same strain,
// so the same u, and no grain feels a net force, where the hull-only mesh pushes its hull grains
// in with u times their faces' area (the layer drained). Asked: below 1e-9 of those forces.
TEST(PoreConstraint, UniformSqueezeWithTheLayerMovesNoGrain) {
  const std::vector<Vec3> x0 = test::random_points(300, 0.05, 7);
  const double kw = 1.0e7, scale = std::cbrt(0.99);
  const PoreMesh mesh = build_pore_mesh(x0, 8, 1, nullptr);
  PoreConstraint layer(mesh, kw, x0.size(),
                       PoreConstraint::boundary_layer_volume(mesh, kBoxVolume));
  PoreConstraint hull_only(mesh, kw, x0.size());
  std::vector<Vec3> x = x0;
  for (Vec3& p : x) p = Vec3{0.5, 0.5, 0.5} + scale * (p - Vec3{0.5, 0.5, 0.5});
  const double box = 0.99 * kBoxVolume;
  double largest_hull = 0.0, largest_layer = 0.0;
  for (const Vec3& f : pore_forces(hull_only, x, box))
    largest_hull = std::max(largest_hull, norm(f));
  for (const Vec3& f : pore_forces(layer, x, box)) largest_layer = std::max(largest_layer, norm(f));
  EXPECT_NEAR(layer.layer_pressure(), 0.01 * kw, 1e-9 * kw);
  EXPECT_NEAR(layer.part_pressure(0), 0.01 * kw, 1e-9 * kw);
  // Every cell shrinks by 0.99: the cells' volume change is -1% exactly, the water's u V sum is
  // 0.01 Kw times the squeezed volume (hand values: a sign or a factor in either sum fails).
  EXPECT_NEAR(hull_only.relative_volume_change(), -0.01, 1e-12);
  EXPECT_NEAR(layer.pressure_volume_sum(), 0.01 * kw * box, 1e-9 * kw * box);
  EXPECT_GT(largest_hull, 0.0);
  EXPECT_LT(largest_layer, 1e-9 * largest_hull);
}

TEST(PoreConstraint, EachPartsPressureIsMinusKwTimesItsStrain) {
  const std::vector<Vec3> x0 = test::packing2000();
  const PoreMesh mesh = build_pore_mesh(x0, 33, 1, nullptr);
  const double kw = 1.0e7;
  PoreConstraint pc(mesh, kw, x0.size());
  // At the reference positions every V_P is summed as V0_P was: exactly no pressure, no force.
  const std::vector<Vec3> at_rest = pore_forces(pc, x0);
  EXPECT_TRUE(
      std::all_of(at_rest.begin(), at_rest.end(), [](const Vec3& f) { return f == Vec3{}; }));
  EXPECT_EQ(pc.energy(), 0.0);
  // Move every 7th grain by up to 2% of a mean radius (~0.6 mm).
  std::vector<Vec3> x = x0;
  const std::vector<Vec3> moved = test::jiggled(x0, 1.2e-5, 3);
  for (std::size_t g = 0; g < x.size(); g += 7) x[g] = moved[g];
  pore_forces(pc, x);

  std::vector<double> v0(static_cast<std::size_t>(mesh.n_parts), 0.0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) v0[mesh.part[c]] += mesh.reference_volume[c];
  const std::vector<double> v = test::part_volumes(mesh, x);
  double largest_strain = 0.0, energy = 0.0, uv = 0.0, volume = 0.0, reference = 0.0;
  for (std::int32_t p = 0; p < mesh.n_parts; ++p) {
    const double eps = (v[p] - v0[p]) / v0[p];
    largest_strain = std::max(largest_strain, std::abs(eps));
    // u_P = -Kw eps_v (a guard: the model's definition; the forces that follow from it are
    // verified by the gradient tests); the volumes are the independent part, Eigen determinants.
    // The two volume sums differ by rounding, ~1e-15 in eps: 1e-12 in eps.
    EXPECT_NEAR(pc.part_pressure(p), -kw * eps, 1e-12 * kw) << "part " << p;
    EXPECT_NEAR(pc.part_volume(p), v[p], 1e-12 * v0[p]);
    EXPECT_DOUBLE_EQ(pc.part_reference_volume(p), v0[p]);
    energy += kw * (v[p] - v0[p]) * (v[p] - v0[p]) / (2 * v0[p]);
    uv += -kw * eps * v[p];
    volume += v[p];
    reference += v0[p];
  }
  ASSERT_GT(largest_strain, 1e-4);  // the test moves something
  // Aggregates against the same sums done here: 1e-9 relative (rounding of 1e-13 per strain).
  EXPECT_NEAR(pc.energy(), energy, 1e-9 * energy);
  EXPECT_NEAR(pc.pressure_volume_sum(), uv, 1e-9 * kw * largest_strain * volume);
  EXPECT_NEAR(pc.relative_volume_change(), volume / reference - 1.0, 1e-12);
  for (std::size_t c = 0; c < mesh.cells.size(); c += 13) {
    EXPECT_NEAR(pc.cell_volume(c), det_volume(x, mesh.cells[c]), 1e-12 * v0[mesh.part[c]]);
    EXPECT_EQ(pc.part_of_cell(c), mesh.part[c]);
  }
  // The wall layers give slivers, a few of which the moves turn inside out.
  std::size_t inverted = 0;
  for (const Cell& c : mesh.cells) inverted += det_volume(x, c) <= 0.0;
  EXPECT_EQ(pc.inverted_cells(), inverted);
}

TEST(PoreConstraint, CountsInvertedCells) {
  const std::vector<Vec3> x0 = test::random_points(200, 0.08, 5);
  const PoreMesh mesh = build_pore_mesh(x0, 8, 1, nullptr);
  PoreConstraint pc(mesh, 1e6, x0.size());
  pore_forces(pc, x0);
  EXPECT_EQ(pc.inverted_cells(), 0u);
  // Push one grain far across its neighbours: some of its cells turn inside out.
  std::vector<Vec3> x = x0;
  x[17] += Vec3{0.3, 0.2, -0.1};
  pore_forces(pc, x);
  std::size_t inverted = 0;
  for (const Cell& c : mesh.cells) inverted += det_volume(x, c) <= 0.0;
  ASSERT_GT(inverted, 0u);
  EXPECT_EQ(pc.inverted_cells(), inverted);
}

// With and without the boundary layer (the packing is 1.678 cm wide). 2000 grains are
// below the size where a team starts: threaded_from 0 so that the loops really are threaded.
TEST(PoreConstraint, SameBitsForAnyThreadCount) {
  const std::vector<Vec3> x0 = test::packing2000();
  const PoreMesh mesh = build_pore_mesh(x0, 33, 1, nullptr);
  const double box = std::pow(0.0168, 3);
  for (const bool layer : {false, true}) {
    PoreConstraint pc(
        mesh, 1e7, x0.size(),
        layer ? std::optional(PoreConstraint::boundary_layer_volume(mesh, box)) : std::nullopt);
    const std::vector<Vec3> x = test::jiggled(x0, 1e-5, 9);
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const std::vector<Vec3> one = pore_forces(pc, x, 0.999 * box, 0);
    const double energy_one = pc.energy();
    omp_set_num_threads(4);
    const std::vector<Vec3> four = pore_forces(pc, x, 0.999 * box, 0);
    omp_set_num_threads(threads);
    EXPECT_EQ(one, four) << "layer " << layer;  // bitwise
    EXPECT_EQ(energy_one, pc.energy()) << "layer " << layer;
  }
}

// Three ranks' shares of a constraint, each holding its own grains (a run of the grain order) and
// the ones it reads, in grain order as a rank does: each own part's volume and each own grain's
// force bitwise the whole constraint's at the same positions, threaded or not; with drainage, the
// water after a step too. The gather hands a share the whole constraint's values (the ranks'
// gather gives them from the owners: engine/parallel/domain.cpp, tests/mpi).
TEST(PoreConstraint, SharesGiveTheWholeConstraintsBitsOnTheirGrains) {
  const std::vector<Vec3> x0 = test::packing2000();
  const PoreMesh mesh = build_pore_mesh(x0, 33, 1, nullptr);
  const double box = std::pow(0.0168, 3), dt = 1e-7;
  const std::vector<Vec3> x = test::jiggled(x0, 1e-5, 9);
  const std::size_t cuts[] = {0, 700, 1400, x0.size()};
  std::vector<std::int32_t> lowest(static_cast<std::size_t>(mesh.n_parts), static_cast<std::int32_t>(x0.size()));
  for (std::size_t c = 0; c < mesh.cells.size(); ++c)
    for (const std::int32_t g : mesh.cells[c]) lowest[mesh.part[c]] = std::min(lowest[mesh.part[c]], g);
  const int threads = omp_get_max_threads();
  for (const bool drains : {false, true}) {
    for (const int team : {1, 4}) {
      omp_set_num_threads(team);
      PoreConstraint whole(mesh, 1e7, x0.size(),
                           drains ? std::nullopt : std::optional(PoreConstraint::boundary_layer_volume(mesh, box)));
      if (drains) whole.drain(flow_network(mesh, x0, 1e-6, 1u << 5, false), {}, 0.0);
      std::vector<PoreConstraint> shares;
      std::vector<std::vector<std::int32_t>> own_parts(3);
      for (int r = 0; r < 3; ++r) {
        for (std::int32_t p = 0; p < mesh.n_parts; ++p)
          if (static_cast<std::size_t>(lowest[p]) >= cuts[r] && static_cast<std::size_t>(lowest[p]) < cuts[r + 1])
            own_parts[r].push_back(p);
        shares.push_back(whole.share(own_parts[r], cuts[r], cuts[r + 1], [&, r](std::span<double> v, std::span<double> u) {
          for (const std::int32_t p : own_parts[r]) {
            EXPECT_EQ(v[p], whole.part_volume(p)) << "part " << p << " of share " << r;  // bitwise
            if (!drains) {
              EXPECT_EQ(u[p], whole.part_pressure(p)) << "part " << p << " of share " << r;
            }
          }
          for (std::int32_t p = 0; p < mesh.n_parts; ++p) {
            v[p] = whole.part_volume(p);
            u[p] = whole.part_pressure(p);
          }
        }));
      }
      std::vector<Vec3> f(x.size());
      whole.add_forces(x, 0.999 * box, f, 0, dt);
      for (int r = 0; r < 3; ++r) {
        std::vector<std::int32_t> held = shares[r].grains_read();
        for (std::size_t g = cuts[r]; g < cuts[r + 1]; ++g) held.push_back(static_cast<std::int32_t>(g));
        std::sort(held.begin(), held.end());
        held.erase(std::unique(held.begin(), held.end()), held.end());
        const std::vector<std::int64_t> global(held.begin(), held.end());
        const auto first = static_cast<std::size_t>(std::lower_bound(held.begin(), held.end(), cuts[r]) - held.begin());
        shares[r].relocate(global, {first, first + cuts[r + 1] - cuts[r]});
        std::vector<Vec3> local_x, local_f(held.size());
        for (const std::int32_t g : held) local_x.push_back(x[g]);
        shares[r].add_forces(local_x, 0.999 * box, local_f, 0, dt);
        int differing = 0;
        for (std::size_t i = first; i < first + cuts[r + 1] - cuts[r]; ++i) differing += !(local_f[i] == f[held[i]]);
        EXPECT_EQ(differing, 0) << "own grains of share " << r << " whose forces differ, " << team << " threads, drains " << drains;
        EXPECT_EQ(shares[r].layer_pressure(), whole.layer_pressure());
        for (std::int32_t p = 0; p < whole.water_parts(); ++p) ASSERT_EQ(shares[r].water(p), whole.water(p)) << p;
        EXPECT_EQ(shares[r].energy(), whole.energy());
        EXPECT_LT(held.size(), x0.size()) << "a share holds fewer grains than the whole";
      }
      if (drains) {
        EXPECT_NE(whole.water(0), whole.part_reference_volume(0));  // the water moved
      }
      if (drains) {  // what a whole constraint takes from a share: its water, and then its state
        PoreConstraint follower(mesh, 1e7, x0.size(), std::nullopt);
        follower.drain(flow_network(mesh, x0, 1e-6, 1u << 5, false), {}, 0.0);
        follower.take_water(shares[1]);
        std::vector<Vec3> g(x.size());
        follower.add_forces(x, 0.999 * box, g, 0, 0.0);
        EXPECT_EQ(follower.energy(), whole.energy());
        EXPECT_EQ(follower.inflow(3), whole.inflow(3));
      }
    }
  }
  omp_set_num_threads(threads);
  EXPECT_THROW(PoreConstraint(mesh, 1e7, x0.size()).share({5, 3}, 0, 10, {}), std::invalid_argument);
}

// The AVX2 loops do the x86-64 loops' operations: the same forces, cell volumes and pressures, to
// the bit, threaded or not.
TEST(PoreConstraint, SameBitsWithAndWithoutAvx2) {
  if (!PoreConstraint::avx2_runnable()) GTEST_SKIP() << "this build or CPU has no AVX2 loops";
  const std::vector<Vec3> x0 = test::packing2000();
  const PoreMesh mesh = build_pore_mesh(x0, 33, 1, nullptr);
  const double box = std::pow(0.0168, 3);
  PoreConstraint pc(mesh, 1e7, x0.size(), PoreConstraint::boundary_layer_volume(mesh, box));
  const std::vector<Vec3> x = test::jiggled(x0, 1e-5, 9);
  const int threads = omp_get_max_threads();
  for (const int team : {1, 4}) {
    omp_set_num_threads(team);
    pc.use_avx2(false);
    const std::vector<Vec3> plain = pore_forces(pc, x, 0.999 * box, 0);
    std::vector<double> plain_volumes(pc.n_cells());
    for (std::size_t c = 0; c < pc.n_cells(); ++c) plain_volumes[c] = pc.cell_volume(c);
    const double plain_layer = pc.layer_pressure();
    pc.use_avx2(true);
    EXPECT_EQ(pore_forces(pc, x, 0.999 * box, 0), plain) << team << " threads";  // bitwise
    for (std::size_t c = 0; c < pc.n_cells(); ++c)
      ASSERT_EQ(pc.cell_volume(c), plain_volumes[c]) << "cell " << c << ", " << team << " threads";
    EXPECT_EQ(pc.layer_pressure(), plain_layer) << team << " threads";
  }
  omp_set_num_threads(threads);
}

// The mass-scaled stiffness sum_P Kw/V0_P g_P g_P^T (g_P = dV_P/dx) assembled densely; with the
// boundary layer one more term, g_L = -sum_P g_P.
Eigen::MatrixXd dense_scaled_stiffness(const PoreMesh& mesh, const std::vector<Vec3>& x,
                                       const std::vector<double>& inv_mass, double kw,
                                       std::optional<double> v0_layer) {
  const auto n = static_cast<Eigen::Index>(3 * x.size());
  Eigen::MatrixXd gradient = Eigen::MatrixXd::Zero(n, mesh.n_parts);  // column P: dV_P/dx
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(mesh.n_parts);
  const double h = 1e-6;  // V is affine in each coordinate: the difference is exact to rounding
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    v0[mesh.part[c]] += mesh.reference_volume[c];
    for (const std::int32_t g : mesh.cells[c]) {
      for (int axis = 0; axis < 3; ++axis) {
        std::vector<Vec3> plus = x, minus = x;
        plus[g][axis] += h;
        minus[g][axis] -= h;
        gradient(3 * g + axis, mesh.part[c]) +=
            (det_volume(plus, mesh.cells[c]) - det_volume(minus, mesh.cells[c])) / (2 * h);
      }
    }
  }
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g_layer = Eigen::VectorXd::Zero(n);  // V_L = V_box - sum_P V_P
  for (std::int32_t p = 0; p < mesh.n_parts; ++p) {
    k += kw / v0[p] * gradient.col(p) * gradient.col(p).transpose();
    g_layer -= gradient.col(p);
  }
  if (v0_layer) k += kw / *v0_layer * g_layer * g_layer.transpose();
  Eigen::VectorXd root_inv_mass(n);
  for (Eigen::Index i = 0; i < n; ++i) root_inv_mass[i] = std::sqrt(inv_mass[i / 3]);
  return root_inv_mass.asDiagonal() * k * root_inv_mass.asDiagonal();
}

// The bound covers the largest eigenvalue of the dense stiffness (1e-9 for the rounding of the
// finite differences), and is not a loose one: within 10x.
void expect_bound_covers_largest_eigenvalue(bool layer) {
  const std::vector<Vec3> x = test::random_points(40, 0.1, 21);
  const double kw = 1e6;
  const PoreMesh mesh = build_pore_mesh(x, 3, 1, nullptr);
  std::vector<double> inv_mass(x.size());
  for (std::size_t g = 0; g < x.size(); ++g)
    inv_mass[g] = g % 5 == 0 ? 0.0 : 1.0 + 0.1 * double(g % 7);
  std::optional<double> v0_layer;
  if (layer) v0_layer = PoreConstraint::boundary_layer_volume(mesh, kBoxVolume);
  const PoreConstraint pc(mesh, kw, x.size(), v0_layer);
  const Eigen::MatrixXd scaled = dense_scaled_stiffness(mesh, x, inv_mass, kw, v0_layer);
  const double largest =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(scaled).eigenvalues().maxCoeff();
  const double bound = pc.max_stiffness_over_mass(x, inv_mass);
  EXPECT_GE(bound, largest * (1 - 1e-9));
  EXPECT_LE(bound, 10 * largest);
}

TEST(PoreConstraint, StiffnessBoundCoversLargestEigenvalue) {
  expect_bound_covers_largest_eigenvalue(false);
}

TEST(PoreConstraint, StiffnessBoundCoversTheBoundaryLayer) {
  expect_bound_covers_largest_eigenvalue(true);
}

TEST(PoreConstraint, RejectsBadArguments) {
  const std::vector<Vec3> x = test::random_points(50, 0.1, 2);
  const PoreMesh mesh = build_pore_mesh(x, 8, 1, nullptr);
  EXPECT_NE(test::message_of<std::invalid_argument>([&] {
              PoreConstraint(mesh, -1.0, x.size());
            }).find("Kw"),
            std::string::npos);
  EXPECT_NE(test::message_of<std::invalid_argument>([&] {
              PoreConstraint(mesh, 1e6, 10);
            }).find("outside [0, 10)"),
            std::string::npos);
  EXPECT_NE(test::message_of<std::invalid_argument>([&] {
              PoreConstraint(mesh, 1e6, x.size(), -1e-3);
            }).find("boundary layer's reference volume"),
            std::string::npos);
  PoreConstraint pc(mesh, 1e6, x.size());
  std::vector<Vec3> too_few(x.size() - 1), forces(x.size());
  EXPECT_NE(test::message_of<std::invalid_argument>([&] {
              pc.add_forces(too_few, 0.0, forces);
            }).find("positions has 49 entries for 50 grains"),
            std::string::npos);
}

}  // namespace
}  // namespace quicksand::pore
