// The pore mesh: Delaunay cells, partition into connected parts, degenerate and bad inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <vector>

#include "engine/pore/pore_constraint.hpp"
#include "pore_test_support.hpp"

namespace quicksand::pore {
namespace {

using test::det_volume;

// Independent face adjacency (a map of sorted vertex triples), for the connectivity checks.
std::vector<std::vector<std::int32_t>> adjacency(const PoreMesh& mesh) {
  std::map<std::array<std::int32_t, 3>, std::vector<std::int32_t>> cells_of_face;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    for (int skip = 0; skip < 4; ++skip) {
      std::array<std::int32_t, 3> f{};
      for (int i = 0, j = 0; i < 4; ++i) {
        if (i != skip) f[j++] = mesh.cells[c][i];
      }
      std::sort(f.begin(), f.end());
      cells_of_face[f].push_back(static_cast<std::int32_t>(c));
    }
  }
  std::vector<std::vector<std::int32_t>> adj(mesh.cells.size());
  for (const auto& [face, cells] : cells_of_face) {
    EXPECT_LE(cells.size(), 2u);
    if (cells.size() == 2) {
      adj[cells[0]].push_back(cells[1]);
      adj[cells[1]].push_back(cells[0]);
    }
  }
  return adj;
}

// Number of parts that are not face-connected.
int disconnected_parts(const PoreMesh& mesh) {
  const auto adj = adjacency(mesh);
  std::vector<int> components(static_cast<std::size_t>(mesh.n_parts), 0);
  std::vector<char> seen(mesh.cells.size(), 0);
  for (std::size_t start = 0; start < mesh.cells.size(); ++start) {
    if (seen[start]) continue;
    ++components[mesh.part[start]];
    std::vector<std::int32_t> stack{static_cast<std::int32_t>(start)};
    seen[start] = 1;
    while (!stack.empty()) {
      const std::int32_t c = stack.back();
      stack.pop_back();
      for (const std::int32_t d : adj[c]) {
        if (!seen[d] && mesh.part[d] == mesh.part[c]) {
          seen[d] = 1;
          stack.push_back(d);
        }
      }
    }
  }
  return static_cast<int>(
      std::count_if(components.begin(), components.end(), [](int k) { return k != 1; }));
}

double total_reference_volume(const PoreMesh& mesh) {
  return std::accumulate(mesh.reference_volume.begin(), mesh.reference_volume.end(), 0.0);
}

// Every cell in canonical order with the reference volume of its vertices, the cells sorted.
void expect_canonical_cells(const PoreMesh& mesh, const std::vector<Vec3>& x) {
  const double mean = total_reference_volume(mesh) / double(mesh.cells.size());
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const Cell& v = mesh.cells[c];
    ASSERT_TRUE(v[0] < v[1] && v[1] < v[2] && v[1] < v[3]) << "cell " << c;
    // V0 as the determinant gives it (1e-12 of the mean cell), positive unless a sliver.
    EXPECT_NEAR(mesh.reference_volume[c], det_volume(x, v), 1e-12 * mean);
    if (mesh.reference_volume[c] >= kSliverFraction * mean) {
      EXPECT_GT(det_volume(x, v), 0.0);
    }
  }
  auto key = [](const Cell& c) {
    return std::array{c[0], c[1], std::min(c[2], c[3]), std::max(c[2], c[3])};
  };
  for (std::size_t c = 1; c < mesh.cells.size(); ++c)
    EXPECT_LT(key(mesh.cells[c - 1]), key(mesh.cells[c]));
}

// n^3 grains of a simple cubic lattice of unit spacing from the origin, each moved by up to
// `jitter`. Exact (jitter 0), CGAL's symbolic perturbation splits each cube into 6 equal cells; a
// tiny jitter breaks the cospherical ties into slivers instead.
std::vector<Vec3> cubic_lattice(int n, double jitter) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<Vec3> x;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) x.push_back(Vec3{i + u(rng), j + u(rng), k + u(rng)});
  return x;
}

// No part's V0_P below kSliverFraction of the mean cell (they are merged away).
void expect_no_tiny_part(const PoreMesh& mesh) {
  std::vector<double> v0(static_cast<std::size_t>(mesh.n_parts), 0.0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) v0[mesh.part[c]] += mesh.reference_volume[c];
  const double mean = total_reference_volume(mesh) / double(mesh.cells.size());
  EXPECT_GE(*std::min_element(v0.begin(), v0.end()), kSliverFraction * mean);
}

// The report's sliver count and smallest |V0| against the mesh itself (a guard: the same counts
// as pore_mesh.cpp; the volumes themselves are checked against Eigen determinants below).
void expect_report_matches(const MeshReport& r, const PoreMesh& mesh) {
  const double mean = total_reference_volume(mesh) / double(mesh.cells.size());
  std::size_t slivers = 0;
  double smallest = INFINITY;
  for (const double v : mesh.reference_volume) {
    slivers += v < kSliverFraction * mean;
    smallest = std::min(smallest, std::abs(v) / mean);
  }
  EXPECT_EQ(r.n_cells, mesh.cells.size());
  EXPECT_EQ(r.n_slivers, slivers);
  EXPECT_DOUBLE_EQ(r.min_relative_volume, smallest);
  EXPECT_EQ(r.n_parts, mesh.n_parts);
}

// Forces at slightly moved positions are finite.
void expect_finite_forces(const PoreMesh& mesh, const std::vector<Vec3>& x0, double amplitude) {
  PoreConstraint pc(mesh, 1e7, x0.size());
  const std::vector<Vec3> x = test::jiggled(x0, amplitude, 4);
  std::vector<Vec3> f(x.size());
  pc.add_forces(x, /*box_volume=*/0.0, f);  // hull-only: no layer reads it
  for (const Vec3& fk : f)
    ASSERT_TRUE(std::isfinite(fk.x) && std::isfinite(fk.y) && std::isfinite(fk.z));
  EXPECT_TRUE(std::isfinite(pc.energy()));
}

TEST(PoreMesh, PartitionIntoConnectedPartsOfAboutNcCells) {
  const std::vector<Vec3> x = test::packing2000();
  for (const double nc : {8.0, 33.0, 100.0}) {
    MeshReport r;
    const PoreMesh mesh = build_pore_mesh(x, nc, 1, &r);
    SCOPED_TRACE(testing::Message() << "Nc " << nc << ": " << r.n_cells << " cells, " << r.n_parts
                                    << " parts, " << r.fragments_moved << " fragments moved");
    expect_canonical_cells(mesh, x);
    expect_report_matches(r, mesh);
    // Every cell in exactly one part, every part used and face-connected.
    ASSERT_EQ(mesh.part.size(), mesh.cells.size());
    std::vector<int> count(static_cast<std::size_t>(mesh.n_parts), 0);
    for (const std::int32_t p : mesh.part) {
      ASSERT_TRUE(p >= 0 && p < mesh.n_parts);
      ++count[p];
    }
    EXPECT_EQ(std::count(count.begin(), count.end(), 0), 0);
    EXPECT_EQ(disconnected_parts(mesh), 0);
    expect_no_tiny_part(mesh);
    // Mean cells per part within 20% of Nc.
    EXPECT_NEAR(r.cells_per_part_mean, nc, 0.2 * nc);
    EXPECT_DOUBLE_EQ(r.cells_per_part_mean, double(mesh.cells.size()) / mesh.n_parts);
    // A rerun gives the identical mesh.
    const PoreMesh again = build_pore_mesh(x, nc, 1, nullptr);
    EXPECT_EQ(again.cells, mesh.cells);
    EXPECT_EQ(again.part, mesh.part);
    EXPECT_EQ(again.reference_volume, mesh.reference_volume);
  }
}

// With the grains on each wall of the 2000-grain packing's box flagged (centre within 1.05 of its
// radius), every cell with three corners on one wall's grains is left out before the partition:
// no kept cell has them, the rest is partitioned as before (connected parts of about Nc cells),
// the report counts the left-out cells, and a set where every cell would go is refused.
TEST(PoreMesh, WallCellsAreLeftOutBeforeThePartition) {
  const PackingFile packing = read_packing(std::string(QUICKSAND_TEST_DATA) + "/packing5k_2000.txt");
  ASSERT_TRUE(packing.box.has_value());
  std::vector<Vec3> x;
  std::vector<std::uint8_t> walls;
  for (const PackedGrain& g : packing.grains) {
    x.push_back(g.position);
    std::uint8_t bits = 0;
    for (int a = 0; a < 3; ++a) {
      if (g.position[a] < 1.05 * g.radius) bits |= static_cast<std::uint8_t>(1u << (2 * a));
      if ((*packing.box)[a] - g.position[a] < 1.05 * g.radius) bits |= static_cast<std::uint8_t>(1u << (2 * a + 1));
    }
    walls.push_back(bits);
  }
  MeshReport all, r;
  build_pore_mesh(x, 33, 1, &all);
  const PoreMesh mesh = build_pore_mesh(x, 33, 1, &r, walls);
  for (const Cell& c : mesh.cells)
    for (int w = 0; w < 6; ++w) {
      int corners = 0;
      for (const std::int32_t g : c) corners += (walls[static_cast<std::size_t>(g)] >> w) & 1;
      ASSERT_LT(corners, 3) << "a kept cell with three corners on wall " << w;
    }
  // The wall cells counted here on the whole mesh, apart from the build's own count.
  std::size_t wall_cells = 0;
  for (const Cell& c : build_pore_mesh(x, 33, 1, nullptr).cells) {
    bool on_one_wall = false;
    for (int w = 0; w < 6; ++w) {
      int corners = 0;
      for (const std::int32_t g : c) corners += (walls[static_cast<std::size_t>(g)] >> w) & 1;
      on_one_wall |= corners >= 3;
    }
    wall_cells += on_one_wall;
  }
  EXPECT_GT(wall_cells, all.n_cells / 10);  // measured 3273 of 12032
  EXPECT_EQ(r.wall_cells_left_out, wall_cells);
  EXPECT_EQ(r.wall_cells_left_out + r.cut_off_cells_left_out + mesh.cells.size(), all.n_cells);
  EXPECT_GT(r.cut_off_cells_left_out, 0u);  // measured 2: a corner cut off, so largest_piece acts
  expect_canonical_cells(mesh, x);
  expect_report_matches(r, mesh);
  EXPECT_EQ(disconnected_parts(mesh), 0);
  EXPECT_NEAR(r.cells_per_part_mean, 33.0, 0.2 * 33.0);
  const std::vector<std::uint8_t> all_on_one_wall(x.size(), 1);
  EXPECT_NE(test::message_of<std::invalid_argument>([&] { build_pore_mesh(x, 33, 1, nullptr, all_on_one_wall); })
                .find("no cell is left"),
            std::string::npos);
  EXPECT_NE(test::message_of<std::invalid_argument>([&] { build_pore_mesh(x, 33, 1, nullptr, std::vector<std::uint8_t>(3, 0)); })
                .find("wall_grains holds 3 grains"),
            std::string::npos);
}

// A draining mesh (WallCells::joined): the z walls' flat cells (three corners on the grains within
// 1.5 radii of a z wall) stay in the mesh, every cell of the plain one with its volume, but out of
// the partition: each joins a neighbour's part, so every part keeps cells of the rest
// (kept_cells), and the parts stay connected.
TEST(PoreMesh, DrainedWallCellsJoinTheirNeighboursParts) {
  const PackingFile packing = read_packing(std::string(QUICKSAND_TEST_DATA) + "/packing5k_2000.txt");
  std::vector<Vec3> x;
  std::vector<std::uint8_t> walls;
  for (const PackedGrain& g : packing.grains) {
    x.push_back(g.position);
    walls.push_back(static_cast<std::uint8_t>((g.position.z < 1.5 * g.radius ? 1u << 4 : 0u) |
                                              ((*packing.box).z - g.position.z < 1.5 * g.radius ? 1u << 5 : 0u)));
  }
  MeshReport r;
  const PoreMesh plain = build_pore_mesh(x, 8, 1, nullptr);
  const PoreMesh mesh = build_pore_mesh(x, 8, 1, &r, walls, WallCells::joined);
  EXPECT_EQ(mesh.cells, plain.cells);
  EXPECT_EQ(mesh.reference_volume, plain.reference_volume);
  const std::vector<char> kept = kept_cells(mesh.cells, walls);
  const auto out = static_cast<std::size_t>(std::count(kept.begin(), kept.end(), 0));
  EXPECT_GT(out, mesh.cells.size() / 20);  // measured 1279 of 12032
  EXPECT_EQ(r.wall_cells_joined, out);
  EXPECT_EQ(r.wall_cells_left_out, 0u);
  std::vector<int> kept_in_part(static_cast<std::size_t>(mesh.n_parts), 0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) kept_in_part[mesh.part[c]] += kept[c];
  EXPECT_EQ(std::count(kept_in_part.begin(), kept_in_part.end(), 0), 0) << "a part of wall cells alone";
  expect_canonical_cells(mesh, x);
  expect_report_matches(r, mesh);
  EXPECT_EQ(disconnected_parts(mesh), 0);
  // The parts are those of the mesh without the wall cells, the wall cells added: as many.
  EXPECT_EQ(mesh.n_parts, build_pore_mesh(x, 8, 1, nullptr, walls).n_parts);
}

TEST(PoreMesh, OneCellPerPartMergesSlivers) {
  const std::vector<Vec3> x = cubic_lattice(6, 1e-12);
  MeshReport r;
  const PoreMesh mesh = build_pore_mesh(x, 1, 1, &r);
  expect_report_matches(r, mesh);
  ASSERT_GT(r.n_slivers, 100u);  // 554 of 1286 cells here
  const double mean = total_reference_volume(mesh) / double(mesh.cells.size());
  std::vector<int> regular(static_cast<std::size_t>(mesh.n_parts), 0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c)
    regular[mesh.part[c]] += mesh.reference_volume[c] >= kSliverFraction * mean;
  // Each part is one regular cell plus any slivers merged into it.
  for (std::int32_t p = 0; p < mesh.n_parts; ++p) EXPECT_EQ(regular[p], 1) << "part " << p;
  EXPECT_EQ(std::size_t(mesh.n_parts), mesh.cells.size() - r.tiny_parts_merged);
  EXPECT_EQ(r.tiny_parts_merged, r.n_slivers);
  EXPECT_EQ(disconnected_parts(mesh), 0);
}

TEST(PoreMesh, CubicLatticeTilesItsBox) {
  for (const double jitter : {0.0, 1e-12}) {
    const std::vector<Vec3> x = cubic_lattice(6, jitter);
    for (const double nc : {1.0, 8.0}) {
      MeshReport r;
      const PoreMesh mesh = build_pore_mesh(x, nc, 1, &r);
      SCOPED_TRACE(testing::Message() << "jitter " << jitter << " Nc " << nc << ": " << r.n_slivers
                                      << " slivers, smallest |V0|/mean " << r.min_relative_volume);
      expect_canonical_cells(mesh, x);
      expect_report_matches(r, mesh);
      if (jitter > 0.0) {
        EXPECT_GT(r.n_slivers, 0u);
      }
      // The cells tile the hull, the box of side 5 (jitter 1e-12 moves it by ~1e-12): 1e-9
      // relative.
      EXPECT_NEAR(total_reference_volume(mesh), 125.0, 1e-9 * 125.0);
      EXPECT_EQ(disconnected_parts(mesh), 0);
      expect_no_tiny_part(mesh);
      expect_finite_forces(mesh, x, 0.01);
    }
  }
}

TEST(PoreMesh, CoplanarWallLayerTilesTheCube) {
  // Grains touching a flat wall at z = 0 (their centres all at one z), random grains above, and the
  // cube's corners, so the hull is the unit cube.
  std::vector<Vec3> x = test::random_points(300, 0.06, 13);
  for (Vec3& p : x) p.z = 0.05 + 0.9 * p.z;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.02, 0.98);
  for (int i = 0; i < 60; ++i) x.push_back(Vec3{u(rng), u(rng), 0.0});
  for (int corner = 0; corner < 8; ++corner)
    x.push_back(Vec3{double(corner & 1), double((corner >> 1) & 1), double(corner >> 2)});
  MeshReport r;
  const PoreMesh mesh = build_pore_mesh(x, 8, 1, &r);
  SCOPED_TRACE(testing::Message() << r.n_slivers << " slivers, smallest |V0|/mean "
                                  << r.min_relative_volume);
  expect_canonical_cells(mesh, x);
  expect_report_matches(r, mesh);
  EXPECT_NEAR(total_reference_volume(mesh), 1.0, 1e-9);  // the unit cube, 1e-9 relative
  EXPECT_EQ(disconnected_parts(mesh), 0);
  expect_no_tiny_part(mesh);
  expect_finite_forces(mesh, x, 1e-3);
}

TEST(PoreMesh, RejectsBadCentres) {
  std::vector<Vec3> x = test::random_points(20, 0.1, 3);
  auto build = [](const std::vector<Vec3>& points, double nc = 8.0) {
    return [points, nc] { build_pore_mesh(points, nc, 1, nullptr); };
  };
  auto has = [](const std::string& message, const std::string& part) {
    return message.find(part) != std::string::npos;
  };
  std::vector<Vec3> nan = x;
  nan[5].y = std::nan("");
  EXPECT_TRUE(
      has(test::message_of<std::invalid_argument>(build(nan)), "grain 5 has a non-finite centre"));
  EXPECT_TRUE(has(test::message_of<std::invalid_argument>(build({x.begin(), x.begin() + 3})),
                  "at least 4"));
  std::vector<Vec3> flat = x;
  for (Vec3& p : flat) p.z = 0.5;
  EXPECT_TRUE(has(test::message_of<std::invalid_argument>(build(flat)), "coplanar"));
  std::vector<Vec3> twice = x;
  twice[9] = twice[2];
  EXPECT_TRUE(has(test::message_of<std::invalid_argument>(build(twice)),
                  "grains 2 and 9 share the centre"));
  EXPECT_TRUE(has(test::message_of<std::invalid_argument>(build(x, 0.5)), "Nc"));
}

TEST(PoreMesh, RestoredArraysAreValidated) {
  const std::vector<Vec3> x = test::random_points(30, 0.1, 8);
  const PoreMesh mesh = build_pore_mesh(x, 4, 1, nullptr);
  const auto error = [&](PoreMesh m) {
    return test::message_of<std::invalid_argument>(
        [&] { make_pore_mesh(m.cells, m.part, m.reference_volume, m.n_parts, x.size()); });
  };
  EXPECT_EQ(error(mesh), "");  // a stored mesh restores as it was
  PoreMesh m = mesh;
  m.part.pop_back();
  EXPECT_NE(error(m).find("part ids"), std::string::npos);
  m = mesh;
  m.reference_volume.push_back(1.0);
  EXPECT_NE(error(m).find("reference volumes"), std::string::npos);
  m = mesh;
  m.cells[3][1] = 30;
  EXPECT_NE(error(m).find("cell 3 has grain index 30 outside [0, 30)"), std::string::npos);
  m = mesh;
  m.cells[4][2] = m.cells[4][0];
  EXPECT_NE(error(m).find("repeats grain"), std::string::npos);
  m = mesh;
  m.part[0] = m.n_parts;
  EXPECT_NE(error(m).find("outside [0, "), std::string::npos);
  m = mesh;
  ++m.n_parts;
  EXPECT_NE(error(m).find("has no cells"), std::string::npos);
  m = mesh;
  for (std::size_t c = 0; c < m.cells.size(); ++c)
    if (m.part[c] == 0) m.reference_volume[c] = -1.0;
  EXPECT_NE(error(m).find("part 0 has reference volume"), std::string::npos);
}

}  // namespace
}  // namespace quicksand::pore
