// Darcy flow between the parts (engine/pore/drainage.*): backward Euler against the closed form of
// two parts and of one part draining, water conserved pair by pair, the network's conductances
// from its geometry, and the constraint's pressures following the stored water.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <span>
#include <vector>

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cstdio>
#include <string>
#include <tuple>

#include "engine/core/grains.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/walls.hpp"
#include "engine/pore/drainage.hpp"
#include "engine/pore/pore_constraint.hpp"
#include "engine/scene/packing_file.hpp"
#include "pore_test_support.hpp"

namespace quicksand::pore {
namespace {

// Two parts at fixed volumes, part 0 holding more water: u_0 - u_1 decays by exactly
// 1 / (1 + lambda dt) a step, lambda = Kw C (1/V0_0 + 1/V0_1) (backward Euler of the exponential),
// and the water moves from one to the other without loss.
TEST(Drainage, TwoPartsEqualiseAsBackwardEulerSays) {
  const double kw = 1e7, c = 2e-11, dt = 1e-6;
  const std::vector<double> v0{3e-9, 5e-9};
  FlowNetwork network;
  network.pairs = {{0, 1, c}};
  Drainage d(network, v0, kw);
  std::vector<double> v = v0, w{v0[0] * (1 + 1e-4), v0[1]}, u(2);
  const double total = w[0] + w[1];
  double gap = kw * (w[0] - v[0]) / v0[0] - kw * (w[1] - v[1]) / v0[1];
  const double factor = 1.0 / (1.0 + kw * c * (1.0 / v0[0] + 1.0 / v0[1]) * dt);
  for (int k = 0; k < 50; ++k) {
    EXPECT_EQ(d.step(v, w, u, dt), 0.0);  // no outlet: nothing leaves
    gap *= factor;
    EXPECT_NEAR(u[0] - u[1], gap, 1e-9 * std::abs(gap)) << k;
    EXPECT_NEAR(w[0] + w[1], total, 1e-15 * total) << k;
    // The pressures are the stored water's.
    EXPECT_NEAR(u[0], kw * (w[0] - v[0]) / v0[0], 1e-9 * std::abs(u[0]));
  }
  EXPECT_LT(std::abs(gap), 0.05 * 1e3);  // most of the 1 kPa difference has gone
  EXPECT_NEAR(d.inflow()[0], -d.inflow()[1], 1e-20);
}

// One part draining through an outlet at u = 0: u falls by 1 / (1 + Kw C dt / V0) a step and the
// water it loses is what the step returns.
TEST(Drainage, OnePartDrainsThroughItsOutlet) {
  const double kw = 1e7, c = 1e-12, dt = 2e-6, v0 = 4e-9;
  FlowNetwork network;
  network.outlets = {{0, c, 0.0}};
  Drainage d(network, {v0}, kw);
  std::vector<double> v{v0 * (1 - 1e-4)}, w{v0}, u(1);
  double expected = kw * (w[0] - v[0]) / v0, drained = 0.0;
  const double start = w[0];
  for (int k = 0; k < 40; ++k) {
    drained += d.step(v, w, u, dt);
    expected /= 1.0 + kw * c * dt / v0;
    EXPECT_NEAR(u[0], expected, 1e-9 * std::abs(expected)) << k;
    EXPECT_NEAR(w[0] + drained, start, 1e-15 * start) << k;
  }
  EXPECT_GT(drained, 0.0);
}

// An outlet to a wall held at u_w (supply C u_w): the part's pressure relaxes to u_w, its
// difference falling by 1 / (1 + Kw C dt / V0) a step, the water coming in (a negative return).
TEST(Drainage, OnePartFillsFromAWallAtAGivenPressure) {
  const double kw = 1e7, c = 1e-12, dt = 2e-6, v0 = 4e-9, wall = 2e3;
  FlowNetwork network;
  network.outlets = {{0, c, c * wall}};
  Drainage d(network, {v0}, kw);
  std::vector<double> v{v0}, w{v0}, u(1);
  double gap = 0.0 - wall, drained = 0.0;
  for (int k = 0; k < 40; ++k) {
    drained += d.step(v, w, u, dt);
    gap /= 1.0 + kw * c * dt / v0;
    EXPECT_NEAR(u[0] - wall, gap, 1e-9 * wall) << k;
    EXPECT_NEAR(w[0] + drained, v0, 1e-15 * v0) << k;
  }
  EXPECT_LT(drained, 0.0);
  EXPECT_GT(u[0], 0.1 * wall);  // 18% of the way in 40 steps
}

// The network of a packing: every pair once with p < q and a conductance > 0; a drained wall's
// outlets are the hull parts facing it, their summed A / d ~ the hull's face area there over the
// parts' depth; the layer joins the hull parts instead and refuses a drained wall.
TEST(Drainage, NetworkFromTheMeshsGeometry) {
  const std::vector<Vec3> x = test::random_points(400, 0.03, 3);
  const PoreMesh mesh = build_pore_mesh(x, 8.0, 1, nullptr);
  const double mobility = 1e-8;
  const FlowNetwork top = flow_network(mesh, x, mobility, 1u << 5, false);
  ASSERT_FALSE(top.pairs.empty());
  ASSERT_FALSE(top.outlets.empty());
  for (std::size_t k = 0; k < top.pairs.size(); ++k) {
    EXPECT_LT(top.pairs[k].p, top.pairs[k].q);
    EXPECT_LT(top.pairs[k].q, mesh.n_parts);
    EXPECT_GT(top.pairs[k].conductance, 0.0);
    if (k) {
      EXPECT_TRUE(std::pair(top.pairs[k - 1].p, top.pairs[k - 1].q) < std::pair(top.pairs[k].p, top.pairs[k].q));
    }
  }
  // Conductance is linear in the mobility; sealed walls give no outlets.
  const FlowNetwork twice = flow_network(mesh, x, 2 * mobility, 1u << 5, false);
  EXPECT_DOUBLE_EQ(twice.outlets[0].conductance, 2 * top.outlets[0].conductance);
  EXPECT_TRUE(flow_network(mesh, x, mobility, 0, false).outlets.empty());
  // Drained top and bottom: two disjoint sets of parts (50 parts across a unit cube).
  const FlowNetwork bottom = flow_network(mesh, x, mobility, 1u << 4, false);
  for (const auto& a : top.outlets)
    for (const auto& b : bottom.outlets) EXPECT_NE(a.part, b.part);
  const FlowNetwork layer = flow_network(mesh, x, mobility, 0, true);
  EXPECT_TRUE(layer.outlets.empty());
  EXPECT_EQ(layer.pairs.back().q, mesh.n_parts);
  EXPECT_THROW(flow_network(mesh, x, mobility, 1u << 5, true), std::invalid_argument);
  EXPECT_THROW(flow_network(mesh, x, 0.0, 0, false), std::invalid_argument);
}

// The calibration on the dense 2000-grain packing: a drained axis' steady flow between its walls
// at 1 kPa and 0 (the network's own linear system, A u = supply) is Darcy's over the hull's
// extent to 1e-9 at Nc = 3, 8 and 33, in at one wall as fast as out at the other. On the whole
// hull-only mesh the raw network of projected face areas conducts far less than the continuum
// (measured 0.33-0.38, 0.44-0.55 and 0.62-0.74 of it along the three axes at Nc 3, 8, 33; held in
// (0.25, 1)): the flat cells between the first layer of grains make the parts along the walls
// thin. On the mesh a draining run builds, those cells along the drained walls (kDrainedWallReach)
// partitioned apart, joined to their neighbours' parts and out of the network's geometry, it
// conducts as the continuum along the drained axis (measured 0.94-0.98; held within 15%), so the
// calibration hardly scales it. (Along x and y it passes 35-170 times the continuum's flow: the
// faces those cells leave facing the side walls link them to the parts there, which is why a
// draining mesh is calibrated along its drained axes only.)
TEST(Drainage, CalibratedNetworkFlowsAtDarcysRate) {
  const PackingFile packing = read_packing(std::string(QUICKSAND_TEST_DATA) + "/packing5k_2000.txt");
  std::vector<Vec3> x;
  Grains grains;
  for (const auto& g : packing.grains) {
    x.push_back(g.position);
    grains.add(static_cast<std::int64_t>(x.size()), g.position, g.radius, 1.0);
  }
  Vec3 lo = x[0], hi = x[0];
  for (const Vec3& p : x)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  const std::uint8_t z_walls = (1u << 4) | (1u << 5);
  const std::vector<std::uint8_t> along_drained =
      wall_grains(grains, Box::around({0, 0, 0}, *packing.box), kDrainedWallReach, z_walls);
  const double mobility = 1e-8, head = 1e3;
  // The network's steady flow at Darcy's rate; returns its raw conductivities.
  auto darcy_flow = [&](const PoreMesh& mesh, std::span<const char> cells, const char* which, double nc) {
    const FlowNetwork n = flow_network(mesh, x, mobility, z_walls, false, {0, 0, 0, 0, head, 0}, cells);
    EXPECT_EQ(n.scale.walls, 1.0) << which << " Nc " << nc;
    std::printf("Nc %g, %s: raw conductivity over the continuum's %.3f %.3f %.3f (x, y, z), pairs scaled by %.4f\n",
                nc, which, n.conductivity_ratio[0], n.conductivity_ratio[1], n.conductivity_ratio[2], n.scale.pairs);
    const auto parts = static_cast<Eigen::Index>(mesh.n_parts);
    std::vector<Eigen::Triplet<double>> entries;
    Eigen::VectorXd supply = Eigen::VectorXd::Zero(parts);
    for (const auto& e : n.pairs)
      for (const auto& [i, j, c] : {std::tuple(e.p, e.p, e.conductance), std::tuple(e.q, e.q, e.conductance),
                                    std::tuple(e.p, e.q, -e.conductance), std::tuple(e.q, e.p, -e.conductance)})
        entries.emplace_back(i, j, c);
    for (const auto& o : n.outlets) {
      entries.emplace_back(o.part, o.part, o.conductance);
      supply[o.part] += o.supply;
    }
    Eigen::SparseMatrix<double> a(parts, parts);
    a.setFromTriplets(entries.begin(), entries.end());
    const Eigen::VectorXd u = Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>(a).solve(supply);
    double in = 0.0, out = 0.0;
    for (const auto& o : n.outlets) (o.supply > 0.0 ? in : out) += std::abs(o.conductance * u[o.part] - o.supply);
    const double darcy = mobility * (hi.x - lo.x) * (hi.y - lo.y) * head / (hi.z - lo.z);
    EXPECT_NEAR(out / darcy, 1.0, 1e-9) << which << " Nc " << nc;
    EXPECT_NEAR(in / darcy, 1.0, 1e-9) << which << " Nc " << nc;
    return n;
  };
  for (const double nc : {3.0, 8.0, 33.0}) {
    const FlowNetwork whole = darcy_flow(build_pore_mesh(x, nc, 1, nullptr), {}, "the whole hull", nc);
    for (const double r : whole.conductivity_ratio) {
      EXPECT_GT(r, 0.25) << "Nc " << nc;
      EXPECT_LT(r, 1.0) << "Nc " << nc;
    }
    EXPECT_GT(whole.scale.pairs, 1.0) << "Nc " << nc;
    const PoreMesh joined = build_pore_mesh(x, nc, 1, nullptr, along_drained, WallCells::joined);
    const FlowNetwork draining =
        darcy_flow(joined, kept_cells(joined.cells, along_drained), "the drained walls' cells out of the network", nc);
    EXPECT_NEAR(draining.conductivity_ratio[2], 1.0, 0.15) << "Nc " << nc;
  }
}

// In the constraint: with the water at V0 the pressures are the undrained law's to the bit, a
// re-evaluation (dt = 0) moves no water, and a squeezed mesh draining through its top loses water
// until its pressures fall, the total (stored + drained) kept to round-off.
TEST(Drainage, ConstraintPressuresFollowTheStoredWater) {
  const std::vector<Vec3> x0 = test::random_points(400, 0.03, 3);
  const PoreMesh mesh = build_pore_mesh(x0, 8.0, 1, nullptr);
  const double kw = 1e7;
  PoreConstraint undrained(mesh, kw, x0.size()), drained(mesh, kw, x0.size());
  drained.drain(flow_network(mesh, x0, 1e-6, 1u << 5, false), {}, 0.0);
  std::vector<Vec3> x = x0;
  for (Vec3& p : x) p.z *= 0.999;  // squeezed 0.1% along z
  std::vector<Vec3> f1(x.size()), f2(x.size());
  undrained.add_forces(x, 0.0, f1);
  drained.add_forces(x, 0.0, f2, 4096, 0.0);
  for (std::int32_t p = 0; p < mesh.n_parts; ++p) EXPECT_EQ(drained.part_pressure(p), undrained.part_pressure(p));
  EXPECT_EQ(f1, f2);
  EXPECT_EQ(drained.energy(), undrained.energy());
  double stored = 0.0;
  for (std::int32_t p = 0; p < mesh.n_parts; ++p) stored += drained.water(p);
  const double mean_start = undrained.pressure_volume_sum();
  // c_v = mobility Kw = 10 m^2/s: 500 steps of 2e-4 s are T_v = 1 for the unit cube drained at its top.
  for (int k = 0; k < 500; ++k) drained.add_forces(x, 0.0, f2, 4096, 2e-4);
  double now = drained.drained_water();
  for (std::int32_t p = 0; p < mesh.n_parts; ++p) now += drained.water(p);
  EXPECT_NEAR(now, stored, 1e-14 * stored);
  EXPECT_GT(drained.drained_water(), 0.0);
  EXPECT_LT(drained.pressure_volume_sum(), 0.2 * mean_start);  // the water drains, its pressure falls
  for (std::int32_t p = 0; p < mesh.n_parts; ++p)
    EXPECT_NEAR(drained.part_pressure(p), -kw * (drained.part_volume(p) - drained.water(p)) / drained.part_reference_volume(p),
                1e-6 * std::abs(drained.part_pressure(p)) + 1e-12);
}

}  // namespace
}  // namespace quicksand::pore
