#include "engine/core/contacts.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "engine/core/reduce.hpp"

namespace quicksand {

void Contacts::relist(const Grains& g, Bounds bounds, double skin, const Material& m,
                      std::size_t threaded_from, GrainRange kept) {
  // Keep the old pairs' springs to merge: both lists are sorted by (first, second).
  const std::vector<std::int32_t> old_first(list_.first().begin(), list_.first().end());
  const std::vector<std::int32_t> old_second(list_.second().begin(), list_.second().end());
  std::vector<Vec3> old_tangential = std::move(tangential_);
  std::vector<Vec3> old_rolling = std::move(rolling_);

  list_.build(g.position, g.radius, bounds, skin, threaded_from, kept);
  const std::size_t pairs = list_.size();
  const auto first = list_.first();
  const auto second = list_.second();
  tangential_.assign(pairs, Vec3{});
  rolling_.assign(m.rolling() || !old_rolling.empty() ? pairs : 0, Vec3{});
  std::size_t o = 0;
  for (std::size_t p = 0; p < pairs && o < old_first.size(); ++p) {
    while (o < old_first.size() && (old_first[o] < first[p] ||
                                    (old_first[o] == first[p] && old_second[o] < second[p])))
      ++o;  // an old pair not listed any more is beyond the skin: it cannot be touching
    if (o < old_first.size() && old_first[o] == first[p] && old_second[o] == second[p]) {
      tangential_[p] = old_tangential[o];
      if (!old_rolling.empty()) rolling_[p] = old_rolling[o];
    }
  }

  dashpot_.resize(pairs);
  const double factor = m.damping_factor();
  for (std::size_t p = 0; p < pairs; ++p)
    dashpot_[p] = normal_dashpot(factor, m.kn, g.inv_mass[first[p]] + g.inv_mass[second[p]]);
  wall_dashpot_.resize(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) wall_dashpot_[i] = normal_dashpot(factor, m.kn, g.inv_mass[i]);
  crossing_at_.resize(pairs);
  crossing_sized_for_ = 0;
}

// Pairs are listed by (first, second), so a grain's contributions, in pair order, are: the pairs
// where it is second (lower first, so earlier pairs), then its own. A serial loop that adds each
// pair's force to first and subtracts it from second therefore sums every grain in one canonical
// order. Threads each take a range of grains and scatter the same way; the only pairs that cross
// ranges (second beyond the range: a thin layer, the grains being sorted spatially) are evaluated
// first and stored, and the grains they reach take them, in pair order, before anything else.
// The sums, and so the whole run, are bitwise the same for any number of threads.
// The lambdas of share() are inlined too, so that all of it is compiled at the caller's level.
#define QUICKSAND_INLINE __attribute__((always_inline))

struct ContactKernel {
  // One thread's share of compute_share() (every thread of the team runs it: it holds barriers).
  // Always inlined into one function per instruction-set level (below), with the batch kernel and
  // the gathering and scattering around it, which take more of a step than the kernel itself.
  template <bool Rolling>
  [[gnu::always_inline]] static inline ContactStats share(Contacts& self, Grains& g,
                                                          const ContactConstants& c, int threads,
                                                          int t);
};

namespace {

template <bool Rolling>
using ShareFunction = ContactStats (*)(Contacts&, Grains&, const ContactConstants&, int, int);

template <bool Rolling>
ContactStats share_here(Contacts& self, Grains& g, const ContactConstants& c, int threads, int t) {
  return ContactKernel::share<Rolling>(self, g, c, threads, t);
}

#if defined(QUICKSAND_DISPATCH)
template <bool Rolling>
[[gnu::target("arch=x86-64-v3")]] ContactStats share_x86_64_v3(Contacts& self, Grains& g,
                                                               const ContactConstants& c,
                                                               int threads, int t) {
  return ContactKernel::share<Rolling>(self, g, c, threads, t);
}

template <bool Rolling>
[[gnu::target("arch=x86-64-v4")]] ContactStats share_x86_64_v4(Contacts& self, Grains& g,
                                                               const ContactConstants& c,
                                                               int threads, int t) {
  return ContactKernel::share<Rolling>(self, g, c, threads, t);
}
#endif

// The plain compilation serves the native build and the portable build's x86-64 baseline.
template <bool Rolling>
ShareFunction<Rolling> share_at(KernelLevel level) {
#if defined(QUICKSAND_DISPATCH)
  if (level == KernelLevel::x86_64_v4) return share_x86_64_v4<Rolling>;
  if (level == KernelLevel::x86_64_v3) return share_x86_64_v3<Rolling>;
#endif
  (void)level;
  return share_here<Rolling>;
}

}  // namespace

GrainRange Contacts::thread_range(int threads, int t) const {
  const auto own = list_.own_begin();
  const std::size_t n = own.empty() ? 0 : own.size() - 1;
  const std::int64_t pairs = static_cast<std::int64_t>(list_.size());
  auto start = [&](int k) -> std::size_t {  // balanced on pair counts
    if (k <= 0) return 0;
    if (k >= threads) return n;
    return std::min(n, static_cast<std::size_t>(
                           std::lower_bound(own.begin(), own.end(), pairs * k / threads) - own.begin()));
  };
  const std::size_t begin = start(t);
  return {begin, std::max(begin, start(t + 1))};
}

void Contacts::prepare_team(bool rolling, int threads) {
  if (rolling && rolling_.size() != list_.size()) rolling_.assign(list_.size(), Vec3{});
  crossing_.resize(std::max<std::size_t>(crossing_.size(), static_cast<std::size_t>(threads)));
  if (threads < 2 || crossing_sized_for_ == threads) return;
  // Each range's crossing pairs (second grain beyond it), as compute_share collects them: a pass
  // over the pairs once a list and team size, beside a relist's cost.
  const auto own = list_.own_begin();
  const auto second = list_.second();
  std::size_t total = 0;
  for (int t = 0; t < threads && !own.empty(); ++t) {
    const GrainRange range = thread_range(threads, t);
    std::size_t count = 0;
    for (auto p = own[range.begin]; p < own[range.end]; ++p) count += static_cast<std::size_t>(second[p]) >= range.end;
    crossing_[static_cast<std::size_t>(t)].pairs.reserve(count);
    total += count;
  }
  if (crossing_results_.size() < total) crossing_results_.resize(total);
  crossing_sized_for_ = threads;
}

ContactStats Contacts::compute_share(Grains& g, const ContactConstants& c, bool rolling, int threads,
                                     int t) {
  return rolling ? share_at<true>(level_)(*this, g, c, threads, t)
                 : share_at<false>(level_)(*this, g, c, threads, t);
}

template <bool Rolling>
ContactStats ContactKernel::share(Contacts& self, Grains& g, const ContactConstants& c,
                                  int threads, int t) {
  const auto first = self.list_.first();
  const auto second = self.list_.second();
  const auto own = self.list_.own_begin();
  const auto partner_begin = self.list_.partner_begin();
  const auto partner = self.list_.partner_pairs();
  std::int64_t touching = 0;
  double max_ratio = 0.0;
  const GrainRange range = self.thread_range(threads, t);
  const auto begin = static_cast<std::int64_t>(range.begin), end = static_cast<std::int64_t>(range.end);
  const std::size_t grains = own.empty() ? 0 : own.size() - 1;
  const std::int64_t counted_from = own.empty() ? 0 : own[std::min(self.counted_.begin, grains)];
  const std::int64_t counted_to = own.empty() ? 0 : own[std::min(self.counted_.end, grains)];

  // A queue of pairs in pair order; `stored` ones (crossing pairs, already evaluated) are not
  // evaluated again but still take their place in the order of the sums.
  ContactBatch<Rolling> batch;
  std::int64_t queue[ContactBatch<Rolling>::kLanes * 2];
  bool stored[ContactBatch<Rolling>::kLanes * 2];
  int queued = 0;
  // Raw pointers held locally: through the lambdas' references the compiler would reload them.
  const Vec3* const x = g.position.data();
  const Vec3* const v = g.velocity.data();
  const Vec3* const w = g.angular_velocity.data();
  const double* const r = g.radius.data();
  const double* const dash = self.dashpot_.data();
  Vec3* const spring_t = self.tangential_.data();
  Vec3* const spring_r = self.rolling_.data();
  const std::int32_t* const pf = first.data();
  const std::int32_t* const ps = second.data();
  auto enqueue = [&, x, v, w, r, dash, spring_t, spring_r, pf, ps](std::int64_t p, bool is_stored) QUICKSAND_INLINE {
    queue[queued] = p;
    stored[queued++] = is_stored;
    if (is_stored) return;
    const std::int32_t i = pf[p], j = ps[p];
    batch.add(x[i], x[j], v[i], v[j], w[i], w[j], r[i], r[j], dash[p], spring_t[p],
              Rolling ? spring_r[p] : Vec3{});
  };
  // Evaluates the batch and hands each queued pair, in order, to `use(p, lane or -1)`.
  auto flush = [&, spring_t, spring_r](auto&& use) QUICKSAND_INLINE {
    batch.evaluate(c);
    for (int q = 0, lane = 0; q < queued; ++q) {
      const std::int64_t p = queue[q];
      if (stored[q]) {
        use(p, -1);
        continue;
      }
      spring_t[p] = batch.tangential(lane);
      if constexpr (Rolling) spring_r[p] = batch.rolling(lane);
      touching += (p >= counted_from && p < counted_to) ? batch.touching(lane) : 0;
      max_ratio = std::max(max_ratio, batch.overlap_ratio[lane]);
      use(p, lane++);
    }
    batch.size = 0;
    queued = 0;
  };

  // 1. Crossing pairs (second grain beyond this range): evaluated and stored for that grain.
  // Only the earlier ranges have them, so all threads share their evaluation evenly.
  // Their results go to the team's list of crossing pairs (every range's in turn), at the place
  // crossing_at_ records: no per-pair arrays for the few pairs that need them.
  auto store = [&](std::int64_t p, int lane) QUICKSAND_INLINE {
    if (lane < 0) return;  // (phase 1 queues no stored pair)
    self.crossing_results_[self.crossing_at_[p]] = {batch.force(lane), batch.torque_i(lane), batch.torque_j(lane)};
  };
  std::vector<std::int64_t>& mine = self.crossing_[t].pairs;
  mine.clear();
  for (std::int64_t i = begin; i < end; ++i)
    for (std::int64_t p = own[i + 1] - 1; p >= own[i] && second[p] >= end; --p) mine.push_back(p);
  const std::size_t room = self.crossing_results_.size();  // read by all before anyone grows it
#pragma omp barrier
  std::size_t total = 0;
  for (int k = 0; k < threads; ++k) total += self.crossing_[k].pairs.size();
  if (total > room) {
#pragma omp single
    self.crossing_results_.resize(total);
  }
  const std::size_t from = total * t / threads, to = total * (t + 1) / threads;
  for (std::size_t at = 0, k = 0; k < static_cast<std::size_t>(threads) && at < to; ++k) {
    const auto& list = self.crossing_[k].pairs;
    for (std::size_t q = 0; q < list.size(); ++q, ++at) {
      if (at < from || at >= to) continue;
      self.crossing_at_[list[q]] = static_cast<std::int32_t>(at);
      enqueue(list[q], false);
      if (batch.full()) flush(store);
    }
  }
  flush(store);
#pragma omp barrier
  // 2. Each grain first takes the crossing pairs of earlier ranges where it is second.
  for (std::int64_t i = begin; i < end; ++i) {
    Vec3 f, tq;
    for (std::int32_t k = partner_begin[i]; k < partner_begin[i + 1]; ++k) {
      const std::int32_t p = partner[k];
      if (first[p] >= begin) break;
      const Contacts::CrossingResult& result = self.crossing_results_[self.crossing_at_[p]];
      f -= result.force_i;
      tq += result.torque_j;
    }
    g.force[i] = f;
    g.torque[i] = tq;
  }
  // 3. Then every pair of the range in pair order: added to first, subtracted from second.
  Vec3* const force = g.force.data();
  Vec3* const torque = g.torque.data();
  auto scatter = [&, pf, ps, force, torque](std::int64_t p, int lane) QUICKSAND_INLINE {
    const std::int32_t i = pf[p], j = ps[p];
    if (lane < 0) {
      const Contacts::CrossingResult& result = self.crossing_results_[self.crossing_at_[p]];
      force[i] += result.force_i;
      torque[i] += result.torque_i;
      return;
    }
    const Vec3 f = batch.force(lane);
    force[i] += f;
    torque[i] += batch.torque_i(lane);
    force[j] -= f;
    torque[j] += batch.torque_j(lane);
  };
  // A listed pair that does not touch (a quarter of them in a packing at rest) would add +0 or -0
  // to its grains' sums, which leaves a sum started at +0 unchanged, and lose its history: it
  // skips the batch, decided by the batch's own test (the same operations in the same order).
  auto apart = [x, r, pf, ps](std::int64_t p) QUICKSAND_INLINE {
    const std::int32_t i = pf[p], j = ps[p];
    const double bx = x[j].x - x[i].x, by = x[j].y - x[i].y, bz = x[j].z - x[i].z;
    const double reach = r[i] + r[j];
    return !(bx * bx + by * by + bz * bz < reach * reach);
  };
  for (std::int64_t p = own[begin]; p < own[end]; ++p) {
    const bool is_stored = second[p] >= end;
    if (!is_stored && apart(p)) {
      spring_t[p] = Vec3{};
      if constexpr (Rolling) spring_r[p] = Vec3{};
      continue;
    }
    enqueue(p, is_stored);
    if (batch.full() || queued == 2 * ContactBatch<Rolling>::kLanes) flush(scatter);
  }
  flush(scatter);
  return {touching, max_ratio};
}

void Contacts::use_kernel_level(KernelLevel level) {
  const std::vector<KernelLevel> levels = runnable_kernel_levels();
  if (std::find(levels.begin(), levels.end(), level) == levels.end())
    throw std::invalid_argument("contacts: kernel level " + std::string(name(level)) +
                                " is not one this build and CPU run");
  level_ = level;
}

std::size_t Contacts::bytes() const {
  return list_.bytes() + (tangential_.size() + rolling_.size()) * sizeof(Vec3) +
         (dashpot_.size() + wall_dashpot_.size()) * sizeof(double) + crossing_at_.size() * sizeof(std::int32_t) +
         crossing_results_.size() * sizeof(CrossingResult);
}

std::vector<SpringRecord> Contacts::records(const Grains& g) const {
  std::vector<SpringRecord> out;
  const auto first = list_.first();
  const auto second = list_.second();
  for (std::size_t p = 0; p < tangential_.size(); ++p) {
    const ContactSprings s{tangential_[p], rolling_.empty() ? Vec3{} : rolling_[p]};
    if (s == ContactSprings{}) continue;
    out.push_back({g.id[first[p]], g.id[second[p]], s});
  }
  return out;
}

void Contacts::restore(const Grains& g, std::span<const SpringRecord> records) {
  std::unordered_map<std::int64_t, std::int32_t> local;
  local.reserve(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) local.emplace(g.id[i], static_cast<std::int32_t>(i));
  const auto second = list_.second();
  const auto own = list_.own_begin();
  for (const SpringRecord& r : records) {
    const auto a = local.find(r.id_i), b = local.find(r.id_j);
    if (a == local.end() || b == local.end())
      throw std::runtime_error("contact history names grain id " +
                               std::to_string(a == local.end() ? r.id_i : r.id_j) +
                               ", which the grains do not have");
    std::int32_t i = a->second, j = b->second;
    ContactSprings springs = r.springs;
    if (i > j) {  // listed the other way round: v_t changes sign with the pair, v_r does not
      std::swap(i, j);
      springs.tangential = -springs.tangential;
    }
    const auto begin = second.begin() + own[i], end = second.begin() + own[i + 1];
    const auto at = std::lower_bound(begin, end, j);
    if (at == end || *at != j)
      throw std::runtime_error("contact history between grains " + std::to_string(r.id_i) +
                               " and " + std::to_string(r.id_j) +
                               ": they are not within the neighbour skin");
    const auto p = at - second.begin();
    tangential_[p] = springs.tangential;
    if (springs.rolling != Vec3{}) {
      if (rolling_.empty()) rolling_.assign(list_.size(), Vec3{});
      rolling_[p] = springs.rolling;
    }
  }
}

}  // namespace quicksand
