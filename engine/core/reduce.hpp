// Reductions whose result does not depend on the number of threads: fixed blocks summed in order.
// This is the one place where a distributed build adds its allreduce over ranks.
#pragma once

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace quicksand {

inline constexpr std::size_t kReductionBlock = 512;

// Below this many items a loop runs on one thread by default: waking a team costs more than it
// saves (and spinning threads on a busy machine cost much more). Results do not depend on it; a
// Simulation carries its own (`threaded_from`), which tests lower to thread small systems.
inline constexpr std::size_t kThreadedFrom = 4096;

// Sums block(begin, end) over fixed blocks covering [0, n), in block order, threaded when n
// exceeds threaded_from; T needs a value-initialised zero and +=.
template <class T, class Block>
T deterministic_block_sum(std::size_t n, std::size_t threaded_from, Block&& block) {
  const std::size_t blocks = (n + kReductionBlock - 1) / kReductionBlock;
  std::vector<T> partial(blocks, T{});
#pragma omp parallel for schedule(static) if (n > threaded_from)
  for (std::size_t b = 0; b < blocks; ++b)
    partial[b] = block(b * kReductionBlock, std::min(n, (b + 1) * kReductionBlock));
  T total{};
  for (const T& p : partial) total += p;
  return total;
}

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
