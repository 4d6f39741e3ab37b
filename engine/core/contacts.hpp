// The grain-grain contacts: the neighbour list, each listed pair's springs (its history) and the
// forces of the last evaluation, in pair-indexed arrays. Forces are computed per pair, then gathered
// per grain in a fixed order, so the result is bitwise the same for any number of threads.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/core/contact_law.hpp"
#include "engine/core/grains.hpp"
#include "engine/core/kernel_level.hpp"
#include "engine/core/neighbour_list.hpp"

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
  // Relists the pairs within `skin`, carrying every existing spring over to the new list.
  void relist(const Grains& g, Bounds bounds, double skin, const Material& m,
              std::size_t threaded_from);
  const NeighbourList& list() const { return list_; }

  // Evaluates every listed pair (updating springs; a pair that no longer overlaps loses its
  // history), then overwrites each grain's force and torque with the sum of its contacts.
  ContactStats compute(Grains& g, const ContactConstants& c, bool rolling,
                       std::size_t threaded_from);

  std::span<const std::int32_t> first() const { return list_.first(); }
  std::span<const std::int32_t> second() const { return list_.second(); }
  std::span<const Vec3> tangential_springs() const { return tangential_; }
  // Empty while the material has no rolling resistance (it costs nothing then).
  std::span<const Vec3> rolling_springs() const { return rolling_; }
  // Each pair's normal dashpot m_e gamma_n, N s/m (set at relist from the masses).
  std::span<const double> dashpots() const { return dashpot_; }
  std::size_t listed() const { return list_.size(); }
  // The instruction-set level compute() runs at (kernel_level.hpp); every level gives the same bits.
  KernelLevel kernel_level() const { return level_; }
  void use_kernel_level(KernelLevel level);  // std::invalid_argument if this CPU cannot run it
  std::size_t bytes() const;

  // History of the touching pairs, for checkpoints; restore() needs relist() to have been called.
  std::vector<SpringRecord> records(const Grains& g) const;
  void restore(const Grains& g, std::span<const SpringRecord> records);

 private:
  friend struct ContactKernel;  // contacts.cpp: one thread's share of compute(), at each level
  template <bool Rolling>
  ContactStats evaluate(Grains& g, const ContactConstants& c, std::size_t threaded_from);

  KernelLevel level_ = default_kernel_level();

  NeighbourList list_;
  std::vector<Vec3> tangential_, rolling_;
  std::vector<double> dashpot_;  // m_e gamma_n per pair, N s/m
  // Results of the pairs that cross thread ranges (only those are written, see contacts.cpp).
  std::vector<Vec3> force_i_, torque_i_, torque_j_;
  std::vector<std::vector<std::int64_t>> crossing_;  // per thread range, rebuilt every evaluation
};

}  // namespace quicksand
