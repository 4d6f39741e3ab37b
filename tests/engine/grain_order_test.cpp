// The grains' spatial order (spatial_order, neighbour_list.hpp): the cells of a grid, x fastest and
// the box's longest axis slowest, so that a run of the order, a rank's grains, is a slab across the
// longest axis (the smallest faces for its ghosts) and a cube keeps the order it always had.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "engine/core/neighbour_list.hpp"

namespace quicksand {
namespace {

// A lattice of n[0] x n[1] x n[2] points of spacing 1, in the box [0, n]; listed z fastest, so that
// no order comes from the input's.
struct Lattice {
  std::vector<Vec3> position;
  Bounds bounds;
};

Lattice lattice(int nx, int ny, int nz) {
  Lattice l{{}, {{0.0, 0.0, 0.0}, {double(nx), double(ny), double(nz)}}};
  for (int x = 0; x < nx; ++x)
    for (int y = 0; y < ny; ++y)
      for (int z = 0; z < nz; ++z) l.position.push_back({x + 0.5, y + 0.5, z + 0.5});
  return l;
}

// The axis along which the order's first half lies wholly below the box's middle (-1: none).
int axis_cut(const Lattice& l, const std::vector<std::int32_t>& order) {
  for (int a = 0; a < 3; ++a) {
    const double middle = 0.5 * (l.bounds.lo[a] + l.bounds.hi[a]);
    bool below = true;
    for (std::size_t k = 0; k < order.size() / 2; ++k) below = below && l.position[order[k]][a] < middle;
    if (below) return a;
  }
  return -1;
}

// Whether the order's first row runs along x: its first `n` grains share y and z, x increasing.
bool rows_along_x(const Lattice& l, const std::vector<std::int32_t>& order, int n) {
  for (int k = 1; k < n; ++k) {
    const Vec3& a = l.position[order[k - 1]];
    const Vec3& b = l.position[order[k]];
    if (!(b.x > a.x && b.y == a.y && b.z == a.z)) return false;
  }
  return true;
}

TEST(GrainOrder, ACubeKeepsXFastestAndZSlowest) {
  const Lattice l = lattice(10, 10, 10);
  const std::vector<std::int32_t> order = spatial_order(l.position, l.bounds, 1.0);
  ASSERT_EQ(order.size(), l.position.size());
  EXPECT_EQ(axis_cut(l, order), 2);
  EXPECT_TRUE(rows_along_x(l, order, 10));
  // Within the margin (1.25) a longer side changes nothing either; past it, it is cut.
  const Lattice within = lattice(12, 10, 10), past = lattice(14, 10, 10);
  EXPECT_EQ(axis_cut(within, spatial_order(within.position, within.bounds, 1.0)), 2);
  EXPECT_EQ(axis_cut(past, spatial_order(past.position, past.bounds, 1.0)), 0);
}

TEST(GrainOrder, AFlatBoxIsCutAcrossItsLongestSide) {
  // x and y alike and twice z (the mirror-tiled 56000-grain packing's shape): y is the slowest,
  // x still along the rows.
  const Lattice flat = lattice(20, 20, 10);
  const std::vector<std::int32_t> order = spatial_order(flat.position, flat.bounds, 1.0);
  EXPECT_EQ(axis_cut(flat, order), 1);
  EXPECT_TRUE(rows_along_x(flat, order, 20));
  // x the longest: it is cut.
  const Lattice long_x = lattice(30, 10, 10);
  EXPECT_EQ(axis_cut(long_x, spatial_order(long_x.position, long_x.bounds, 1.0)), 0);
  // A tall box keeps z slowest.
  const Lattice tall = lattice(10, 10, 30);
  EXPECT_EQ(axis_cut(tall, spatial_order(tall.position, tall.bounds, 1.0)), 2);
}

}  // namespace
}  // namespace quicksand
