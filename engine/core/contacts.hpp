// The grain-grain contacts: the neighbour list and each listed pair's springs (its history), in
// pair-indexed arrays. Forces are computed per pair and added to each grain in a fixed order, so
// the result is bitwise the same for any number of threads.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/core/contact_law.hpp"
#include "engine/core/grains.hpp"
#include "engine/core/kernel_level.hpp"
#include "engine/core/neighbour_list.hpp"
#include "engine/core/reduce.hpp"

namespace quicksand {

// One contact's history as a checkpoint stores it: the pair by global grain ids.
struct SpringRecord {
  std::int64_t id_i, id_j;
  ContactSprings springs;
};

struct ContactStats {
  std::int64_t touching = 0;      // pairs with overlap > 0
  double max_overlap_ratio = 0.0;  // max overlap / smaller radius
};

class Contacts {
 public:
  // Relists the pairs within `skin` that have a grain in `kept` (NeighbourList::build), carrying
  // every existing spring over to the new list.
  void relist(const Grains& g, Bounds bounds, double skin, const Material& m,
              std::size_t threaded_from, GrainRange kept = {0, static_cast<std::size_t>(-1)});
  const NeighbourList& list() const { return list_; }

  // Evaluates every listed pair (updating springs; a pair that no longer overlaps loses its
  // history), then overwrites each grain's force and torque with the sum of its contacts: thread t
  // of a team of `threads` does the grains of thread_range(threads, t), and every thread of the
  // team must call it (it holds barriers). prepare_team() first, outside the team's region: it
  // makes the room the team's lists need, so that no allocation (whose failure could not leave
  // the region as an exception) happens inside it for a team of `threads`.
  // Each thread's grains have their contact forces when its call returns.
  void prepare_team(bool rolling, int threads);
  ContactStats compute_share(Grains& g, const ContactConstants& c, bool rolling, int threads, int t);
  // Thread t's grains: ranges balanced on the listed pairs. The team's other passes over the grains
  // take the same ranges (TeamBlockSums, reduce.hpp), which leaves each grain's data with one core.
  // The forces do not depend on the ranges.
  GrainRange thread_range(int threads, int t) const;

  std::span<const std::int32_t> first() const { return list_.first(); }
  std::span<const std::int32_t> second() const { return list_.second(); }
  std::span<const Vec3> tangential_springs() const { return tangential_; }
  // Empty while the material has no rolling resistance (it costs nothing then).
  std::span<const Vec3> rolling_springs() const { return rolling_; }
  // Each pair's normal dashpot m_e gamma_n, N s/m (set at relist from the masses).
  std::span<const double> dashpots() const { return dashpot_; }
  // Each grain's dashpot against a wall, N s/m (set at relist too: a division and a square root
  // each wall contact took a fifth of the walls' pass).
  std::span<const double> wall_dashpots() const { return wall_dashpot_; }
  std::size_t listed() const { return list_.size(); }
  // The pairs compute_share() counts as touching: those whose first grain is in `first` (a
  // rank's own grains: a pair shared with a ghost is counted by one rank). All by default.
  void count_pairs_of(GrainRange first) { counted_ = first; }
  // The instruction-set level compute_share() runs at (kernel_level.hpp); every level gives the same bits.
  KernelLevel kernel_level() const { return level_; }
  void use_kernel_level(KernelLevel level);  // std::invalid_argument if this CPU cannot run it
  std::size_t bytes() const;

  // History of the touching pairs, for checkpoints; restore() needs relist() to have been called.
  std::vector<SpringRecord> records(const Grains& g) const;
  void restore(const Grains& g, std::span<const SpringRecord> records);

 private:
  friend struct ContactKernel;  // contacts.cpp: one thread's share of compute_share(), at each level

  KernelLevel level_ = default_kernel_level();
  GrainRange counted_{0, static_cast<std::size_t>(-1)};

  NeighbourList list_;
  std::vector<Vec3> tangential_, rolling_;
  std::vector<double> dashpot_;       // m_e gamma_n per pair, N s/m
  std::vector<double> wall_dashpot_;  // m gamma_n per grain against a wall, N s/m
  // Results of the pairs that cross thread ranges, in the team's list of them, and each such
  // pair's place in it (written for those pairs only, every evaluation; see contacts.cpp).
  struct CrossingResult {
    Vec3 force_i, torque_i, torque_j;
  };
  std::vector<CrossingResult> crossing_results_;
  std::vector<std::int32_t> crossing_at_;
  // Per thread range, rebuilt every evaluation; a cache line each, or every thread's push_back
  // would take the line of its neighbours' lists from their cores.
  struct alignas(64) CrossingPairs {
    std::vector<std::int64_t> pairs;
  };
  std::vector<CrossingPairs> crossing_;
  int crossing_sized_for_ = 0;  // the team size the lists have room for since the last relist
};

}  // namespace quicksand
