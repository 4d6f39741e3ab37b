// Reductions whose result does not depend on the number of threads: fixed blocks summed in order.
// This is the one place where a distributed build adds its allreduce over ranks: each rank owns
// whole blocks (engine/parallel/domain.hpp), so the ranks' partial sums, gathered in rank order,
// are the blocks of one process in block order.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/core/comm.hpp"
#include "engine/core/team_region.hpp"

namespace quicksand {

inline constexpr std::size_t kReductionBlock = 512;

// Below this many items a loop outside a simulation's step (a measure, a set-up) runs on one thread
// by default: waking a team costs more than it saves, and after a parallel region the team's idle
// threads spin for milliseconds, taking cores that other runs on a busy machine need.
inline constexpr std::size_t kThreadedFrom = 4096;

// The same for a simulation's step (Simulation::threaded_from), whose passes share one parallel
// region: two threads are 1.37 x one at 403 grains, 1.58 x at 811 (docs/benchmarks.md, "Threads
// for small samples"). Results do not depend on it; tests lower it to thread small systems, and
// TeamChoice keeps a run on one thread where other processes keep the cores busy.
inline constexpr std::size_t kTeamFrom = 512;

// A thread's share of the grains, [begin, end).
struct GrainRange {
  std::size_t begin = 0, end = 0;
};

inline std::size_t reduction_blocks(std::size_t n) { return (n + kReductionBlock - 1) / kReductionBlock; }

template <class T>
T sum_in_order(const std::vector<T>& partial) {
  T total{};
  for (const T& p : partial) total += p;
  return total;
}

// The same over every rank's blocks (each rank's in block order, the ranks in rank order).
template <class T>
T sum_in_order(const std::vector<T>& partial, const Comm* ranks) {
  return ranks ? sum_in_order(all_gather(*ranks, partial)) : sum_in_order(partial);
}

// block(begin, end) of each fixed block covering `grains` (from its first), in block order,
// threaded when they exceed threaded_from.
template <class T, class Block>
std::vector<T> block_partials(GrainRange grains, std::size_t threaded_from, Block&& block) {
  const std::size_t n = grains.end - grains.begin, blocks = reduction_blocks(n);
  std::vector<T> partial(blocks, T{});
  team_region(n > threaded_from, [&] {
#pragma omp for schedule(static)
    for (std::size_t b = 0; b < blocks; ++b)
      partial[b] = block(grains.begin + b * kReductionBlock, grains.begin + std::min(n, (b + 1) * kReductionBlock));
  });
  return partial;
}

// Their sum over [0, n) in one process; T needs a value-initialised zero and +=.
template <class T, class Block>
T deterministic_block_sum(std::size_t n, std::size_t threaded_from, Block&& block) {
  return sum_in_order(block_partials<T>(GrainRange{0, n}, threaded_from, std::forward<Block>(block)));
}

// The same over `grains` and, with `ranks`, over every rank's (a distributed run's own grains:
// Simulation::owned()); T trivially copyable too.
template <class T, class Block>
T deterministic_block_sum(GrainRange grains, std::size_t threaded_from, const Comm* ranks, Block&& block) {
  return sum_in_order(block_partials<T>(grains, threaded_from, std::forward<Block>(block)), ranks);
}

// The fixed-block sums of deterministic_block_sum made by a team whose threads each own a range of
// grains (Contacts::thread_range), so that every pass of a step finds a grain's data on the core
// that last wrote it; the ranges need not start on block boundaries. Thread t sums every block
// that starts in its range, up to the range's end; the grains its range starts with that belong
// to an earlier block (its head) it keeps item by item, and total() adds those, in thread order,
// to their block: every block is summed in grain order. A block function is
// block(begin, end, sink), giving each grain's terms to sink.add(Item); T needs add(Item) and +=.
// The blocks count from grain `origin` (a rank's first own grain, whose global index starts a
// block; 0 in one process), and the grains summed are [origin, origin + n).
template <class T, class Item>
class TeamBlockSums {
 public:
  TeamBlockSums(std::size_t n, int threads, std::size_t origin = 0)
      : partial_(reduction_blocks(n)), heads_(threads), origin_(origin), end_(origin + n) {}

  template <class Block>
  void add_range(int t, GrainRange range, Block&& block) {
    Head& head = heads_[t];
    std::size_t i = std::max(range.begin, origin_) - origin_;
    const std::size_t end = std::max(std::min(range.end, end_), origin_) - origin_;
    if (i < end && i % kReductionBlock != 0) {
      head.block = i / kReductionBlock;
      const std::size_t stop = std::min(end, (head.block + 1) * kReductionBlock);
      block(origin_ + i, origin_ + stop, head);
      i = stop;
    }
    for (; i < end; i += kReductionBlock) {
      T sum{};
      block(origin_ + i, origin_ + std::min(end, i + kReductionBlock), sum);
      partial_[i / kReductionBlock] = sum;
    }
  }

  // After the team; with `ranks`, the sum over every rank's blocks.
  T total(const Comm* ranks = nullptr) {
    merge_heads();
    return sum_in_order(partial_, ranks);
  }

  // The sum over every rank's blocks, in the same one gather as every rank's `mine` (a trivially
  // copyable value, e.g. the step's contact statistics), which `every` receives in rank order:
  // one collective where two values would take three.
  template <class Extra>
  T total(const Comm& ranks, const Extra& mine, std::vector<Extra>& every) {
    static_assert(std::is_trivially_copyable_v<Extra> && std::is_trivially_copyable_v<T>);
    merge_heads();
    const std::uint64_t blocks = partial_.size();
    std::vector<std::byte> out(sizeof blocks + sizeof(Extra) + blocks * sizeof(T));
    std::memcpy(out.data(), &blocks, sizeof blocks);
    std::memcpy(out.data() + sizeof blocks, &mine, sizeof(Extra));
    if (blocks) std::memcpy(out.data() + sizeof blocks + sizeof(Extra), partial_.data(), blocks * sizeof(T));
    const std::vector<std::byte> all = ranks.all_gather(out);
    every.clear();
    T sum{};  // the blocks in rank order, as sum_in_order over the gathered partials
    for (std::size_t at = 0; at < all.size();) {
      std::uint64_t count = 0;
      std::memcpy(&count, all.data() + at, sizeof count);
      every.emplace_back();
      std::memcpy(&every.back(), all.data() + at + sizeof count, sizeof(Extra));
      at += sizeof count + sizeof(Extra);
      for (std::uint64_t k = 0; k < count; ++k, at += sizeof(T)) {
        T p;
        std::memcpy(&p, all.data() + at, sizeof(T));
        sum += p;
      }
    }
    return sum;
  }

 private:
  // A cache line of its own: the threads fill theirs at once. Its items grow inside the team's
  // region, which an exception may not leave: a failed allocation is kept and thrown after it.
  struct alignas(64) Head {
    std::size_t block = 0;
    std::vector<Item> items;
    bool out_of_memory = false;
    void add(const Item& item) {
      try {
        items.push_back(item);
      } catch (const std::bad_alloc&) {
        out_of_memory = true;
      }
    }
  };
  void merge_heads() {
    for (const Head& head : heads_) {
      if (head.out_of_memory) throw std::bad_alloc();
      for (const Item& item : head.items) partial_[head.block].add(item);
    }
  }

  std::vector<T> partial_;
  std::vector<Head> heads_;
  std::size_t origin_, end_;
};

// A sum of doubles as TeamBlockSums makes it.
struct Sum {
  double value = 0.0;
  void add(double term) { value += term; }
  Sum& operator+=(const Sum& o) {
    value += o.value;
    return *this;
  }
};

// deterministic_block_sum's block function that sums term(i) item by item.
template <class T, class Term>
auto item_sums(Term& term) {
  return [&term](std::size_t begin, std::size_t end) {
    T s{};
    for (std::size_t i = begin; i < end; ++i) s += term(i);
    return s;
  };
}

// Sums term(i) for i in [0, n).
template <class T, class Term>
T deterministic_sum(std::size_t n, std::size_t threaded_from, Term&& term) {
  return deterministic_block_sum<T>(n, threaded_from, item_sums<T>(term));
}

// The same over `grains` and, with `ranks`, over every rank's (a distributed run's own grains:
// Simulation::owned()).
template <class T, class Term>
T deterministic_sum(GrainRange grains, std::size_t threaded_from, const Comm* ranks, Term&& term) {
  return deterministic_block_sum<T>(grains, threaded_from, ranks, item_sums<T>(term));
}

// The same with the default threshold, for measurements outside a simulation's step.
template <class T, class Term>
T deterministic_sum(std::size_t n, Term&& term) {
  return deterministic_sum<T>(n, kThreadedFrom, std::forward<Term>(term));
}

}  // namespace quicksand
