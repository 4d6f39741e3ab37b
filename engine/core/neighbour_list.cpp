#include "engine/core/neighbour_list.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "engine/core/reduce.hpp"
#include "engine/core/team_region.hpp"

namespace quicksand {
namespace {

// A uniform grid of cubic-ish cells with a counting sort of the grains into them.
struct CellGrid {
  Vec3 origin;
  std::array<int, 3> count{};
  std::array<double, 3> inv_size{};
  std::vector<std::int32_t> start;  // grains of cell c: members[start[c] .. start[c + 1])
  std::vector<std::int32_t> members;

  CellGrid(std::span<const Vec3> position, Bounds b, double spacing) : origin(b.lo) {
    // A huge, sparse box (a few free grains) must not allocate a huge grid: widen the cells until
    // there are at most about 4 per grain (bigger cells only cost more distance tests).
    const double volume = std::max(b.hi[0] - b.lo[0], spacing) * std::max(b.hi[1] - b.lo[1], spacing) *
                          std::max(b.hi[2] - b.lo[2], spacing);
    const double max_cells = 4.0 * static_cast<double>(position.size()) + 64.0;
    spacing = std::max(spacing, std::cbrt(volume / max_cells));
    for (int a = 0; a < 3; ++a) {
      const double extent = std::max(b.hi[a] - b.lo[a], spacing);
      count[a] = std::max(1, static_cast<int>(extent / spacing));
      inv_size[a] = count[a] / extent;
    }
    const std::size_t cells = static_cast<std::size_t>(count[0]) * count[1] * count[2];
    start.assign(cells + 1, 0);
    std::vector<std::int32_t> cell_of(position.size());
    for (std::size_t i = 0; i < position.size(); ++i) {
      cell_of[i] = index(coords(position[i]));
      ++start[cell_of[i] + 1];
    }
    std::partial_sum(start.begin(), start.end(), start.begin());
    members.resize(position.size());
    std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < position.size(); ++i)
      members[fill[cell_of[i]]++] = static_cast<std::int32_t>(i);
  }

  std::array<int, 3> coords(const Vec3& x) const {
    std::array<int, 3> c{};
    for (int a = 0; a < 3; ++a) {
      const double s = (x[a] - origin[a]) * inv_size[a];
      // Strays, infinities and NaN (which compares false) are clamped into the grid: a blown-up
      // state must reach the blow-up guard, not index out of the grid.
      c[a] = s >= 0.0 ? (s < count[a] ? static_cast<int>(s) : count[a] - 1) : 0;
    }
    return c;
  }
  int index(const std::array<int, 3>& c) const { return (c[2] * count[1] + c[1]) * count[0] + c[0]; }
};

// z, unless x or y is longer than it by more than kSlowestAxisMargin: then the longer of those,
// y where they are alike (so that x stays the fastest, along the rows; where x is the slowest, z
// takes its place as the fastest).
int slowest_axis(Bounds bounds) {
  const auto extent = [&](int a) { return bounds.hi[a] - bounds.lo[a]; };
  int slowest = 2;
  for (const int a : {1, 0})
    if (extent(a) > kSlowestAxisMargin * extent(2) && extent(a) > extent(slowest)) slowest = a;
  return slowest;
}

}  // namespace

void NeighbourList::build(std::span<const Vec3> position, std::span<const double> radius,
                          Bounds bounds, double skin, std::size_t threaded_from, GrainRange kept) {
  const std::size_t n = position.size();
  if (n > static_cast<std::size_t>(INT32_MAX)) throw std::length_error("too many grains");
  const double r_max = n ? *std::max_element(radius.begin(), radius.end()) : 0.0;
  const CellGrid grid(position, bounds, 2.0 * r_max + skin);

  // Two passes over the same candidate search, count then fill, so that threads write disjoint
  // ranges and the list comes out identical for any thread count.
  std::vector<std::int32_t> count(n + 1, 0);
  const auto is_kept = [&](std::size_t i) { return i >= kept.begin && i < kept.end; };
  auto for_each_neighbour = [&](std::size_t i, auto&& emit) {
    const bool i_kept = is_kept(i);
    const auto c = grid.coords(position[i]);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::array<int, 3> o{c[0] + dx, c[1] + dy, c[2] + dz};
          if (o[0] < 0 || o[1] < 0 || o[2] < 0 || o[0] >= grid.count[0] ||
              o[1] >= grid.count[1] || o[2] >= grid.count[2])
            continue;
          const int cell = grid.index(o);
          for (std::int32_t k = grid.start[cell]; k < grid.start[cell + 1]; ++k) {
            const std::int32_t j = grid.members[k];
            if (static_cast<std::size_t>(j) <= i || !(i_kept || is_kept(static_cast<std::size_t>(j)))) continue;
            const double reach = radius[i] + radius[j] + skin;
            if (norm2(position[j] - position[i]) < reach * reach) emit(j);
          }
        }
  };
  team_region(n > threaded_from, [&] {
#pragma omp for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
      std::int32_t found = 0;
      for_each_neighbour(i, [&](std::int32_t) { ++found; });
      count[i + 1] = found;
    }
  });
  own_begin_.assign(n + 1, 0);
  std::partial_sum(count.begin(), count.end(), own_begin_.begin());
  const std::size_t pairs = own_begin_[n];
  first_.resize(pairs);
  second_.resize(pairs);
  team_region(n > threaded_from, [&] {
#pragma omp for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
      std::int32_t at = own_begin_[i];
      for_each_neighbour(i, [&](std::int32_t j) {
        first_[at] = static_cast<std::int32_t>(i);
        second_[at++] = j;
      });
      std::sort(second_.begin() + own_begin_[i], second_.begin() + at);
    }
  });

  // Reverse index: for each grain the pairs where it is second, in increasing pair order.
  partner_begin_.assign(n + 1, 0);
  for (std::size_t p = 0; p < pairs; ++p) ++partner_begin_[second_[p] + 1];
  std::partial_sum(partner_begin_.begin(), partner_begin_.end(), partner_begin_.begin());
  partner_pairs_.resize(pairs);
  std::vector<std::int32_t> fill(partner_begin_.begin(), partner_begin_.end() - 1);
  for (std::size_t p = 0; p < pairs; ++p)
    partner_pairs_[fill[second_[p]]++] = static_cast<std::int32_t>(p);

  reference_.assign(position.begin(), position.end());
  skin_ = skin;
}

std::size_t NeighbourList::bytes() const {
  return sizeof(std::int32_t) * (first_.size() + second_.size() + own_begin_.size() +
                                 partner_begin_.size() + partner_pairs_.size()) +
         sizeof(Vec3) * reference_.size();
}

std::vector<std::int32_t> spatial_order(std::span<const Vec3> position, Bounds bounds,
                                        double spacing) {
  const int slowest = slowest_axis(bounds);
  if (slowest == 2) return CellGrid(position, bounds, spacing).members;
  // The grid of the centres with that axis and z swapped.
  std::vector<Vec3> swapped(position.begin(), position.end());
  for (Vec3& x : swapped) std::swap(x[slowest], x[2]);
  std::swap(bounds.lo[slowest], bounds.lo[2]);
  std::swap(bounds.hi[slowest], bounds.hi[2]);
  return CellGrid(swapped, bounds, spacing).members;
}

}  // namespace quicksand
