// Reductions whose result does not depend on the number of threads: fixed blocks summed in order.
// This is the one place where a distributed build adds its allreduce over ranks.
#pragma once

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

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

// Sums block(begin, end) over fixed blocks covering [0, n), in block order, threaded when n
// exceeds threaded_from; T needs a value-initialised zero and +=.
template <class T, class Block>
T deterministic_block_sum(std::size_t n, std::size_t threaded_from, Block&& block) {
  const std::size_t blocks = reduction_blocks(n);
  std::vector<T> partial(blocks, T{});
#pragma omp parallel for schedule(static) if (n > threaded_from)
  for (std::size_t b = 0; b < blocks; ++b)
    partial[b] = block(b * kReductionBlock, std::min(n, (b + 1) * kReductionBlock));
  return sum_in_order(partial);
}

// The fixed-block sums of deterministic_block_sum made by a team whose threads each own a range of
// grains (Contacts::thread_range), so that every pass of a step finds a grain's data on the core
// that last wrote it; the ranges need not start on block boundaries. Thread t sums every block
// that starts in its range, up to the range's end; the grains its range starts with that belong
// to an earlier block (its head) it keeps item by item, and total() adds those, in thread order,
// to their block: every block is summed in grain order. A block function is
// block(begin, end, sink), giving each grain's terms to sink.add(Item); T needs add(Item) and +=.
template <class T, class Item>
class TeamBlockSums {
 public:
  TeamBlockSums(std::size_t n, int threads) : partial_(reduction_blocks(n)), heads_(threads) {}

  template <class Block>
  void add_range(int t, GrainRange range, Block&& block) {
    Head& head = heads_[t];
    std::size_t i = range.begin;
    if (i < range.end && i % kReductionBlock != 0) {
      head.block = i / kReductionBlock;
      const std::size_t stop = std::min(range.end, (head.block + 1) * kReductionBlock);
      block(i, stop, head);
      i = stop;
    }
    for (; i < range.end; i += kReductionBlock) {
      T sum{};
      block(i, std::min(range.end, i + kReductionBlock), sum);
      partial_[i / kReductionBlock] = sum;
    }
  }

  // After the team.
  T total() {
    for (const Head& head : heads_)
      for (const Item& item : head.items) partial_[head.block].add(item);
    return sum_in_order(partial_);
  }

 private:
  struct alignas(64) Head {  // a cache line of its own: the threads fill theirs at once
    std::size_t block = 0;
    std::vector<Item> items;
    void add(const Item& item) { items.push_back(item); }
  };
  std::vector<T> partial_;
  std::vector<Head> heads_;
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

// Sums term(i) for i in [0, n).
template <class T, class Term>
T deterministic_sum(std::size_t n, std::size_t threaded_from, Term&& term) {
  return deterministic_block_sum<T>(n, threaded_from, [&](std::size_t begin, std::size_t end) {
    T s{};
    for (std::size_t i = begin; i < end; ++i) s += term(i);
    return s;
  });
}

// The same with the default threshold, for measurements outside a simulation's step.
template <class T, class Term>
T deterministic_sum(std::size_t n, Term&& term) {
  return deterministic_sum<T>(n, kThreadedFrom, std::forward<Term>(term));
}

}  // namespace quicksand
