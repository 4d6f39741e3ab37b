// Verlet half list from a cell grid: every pair (i < j) whose surfaces are closer than `skin`,
// sorted by (i, j). Building costs O(N); the list stays valid until some grain has moved more than
// skin / 2 since the build, so a static packing is listed once.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/core/reduce.hpp"
#include "engine/core/vec3.hpp"

namespace quicksand {

struct Bounds {
  Vec3 lo, hi;
};

class NeighbourList {
 public:
  // Lists the pairs of `position` (radii `radius`) inside `bounds` (grains outside are clamped to
  // the border cells, so a stray grain is still found by its neighbours) that have a grain in
  // `kept` (a rank's own grains: its ghosts' pairs among themselves are not its to sum).
  // Threaded from threaded_from grains on (reduce.hpp); the list does not depend on it.
  void build(std::span<const Vec3> position, std::span<const double> radius, Bounds bounds,
             double skin, std::size_t threaded_from, GrainRange kept = {0, static_cast<std::size_t>(-1)});
  // Positions at the last build: the list is stale once a grain has moved more than half the skin
  // from its reference (the integrator checks that while it moves the grains).
  std::span<const Vec3> reference() const { return reference_; }
  double stale_distance2() const { return 0.25 * skin_ * skin_; }

  std::size_t size() const { return first_.size(); }
  std::span<const std::int32_t> first() const { return first_; }
  std::span<const std::int32_t> second() const { return second_; }
  // Pairs in which grain i is the first member: [own_begin[i], own_begin[i + 1]).
  std::span<const std::int32_t> own_begin() const { return own_begin_; }
  // Pairs in which grain i is the second member: partner_pairs[partner_begin[i] .. [i + 1]).
  std::span<const std::int32_t> partner_begin() const { return partner_begin_; }
  std::span<const std::int32_t> partner_pairs() const { return partner_pairs_; }
  std::size_t bytes() const;

 private:
  std::vector<std::int32_t> first_, second_, own_begin_, partner_begin_, partner_pairs_;
  std::vector<Vec3> reference_;  // positions at the last build
  double skin_ = 0.0;
};

// Grain order along the cells of a grid of the given spacing (x fastest, z slowest): listing
// grains in this order keeps neighbours close in memory. Where x or y is the box's longest axis by
// more than kSlowestAxisMargin (a flat box), it becomes the slowest, trading places with z: a run of the
// order (a rank's grains, Domain) is then a slab across the longest axis, whose faces, which the
// ghosts cover, are the smallest; a cube keeps x, y, z.
inline constexpr double kSlowestAxisMargin = 1.25;
std::vector<std::int32_t> spatial_order(std::span<const Vec3> position, Bounds bounds,
                                        double spacing);

}  // namespace quicksand
