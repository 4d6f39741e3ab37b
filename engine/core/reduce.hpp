// Reductions whose result does not depend on the number of threads: fixed blocks summed in order.
// This is the one place where a distributed build adds its allreduce over ranks.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace quicksand {

inline constexpr std::size_t kReductionBlock = 512;

// Below this many items a loop runs on one thread: waking a team costs more than it saves (and
// spinning threads on a busy machine cost much more). Results do not depend on it; tests lower it
// to exercise the threaded paths on small systems.
inline std::size_t parallel_threshold = 4096;

// Sums block(begin, end) over fixed blocks covering [0, n), in block order; T needs a
// value-initialised zero and +=.
template <class T, class Block>
T deterministic_block_sum(std::size_t n, Block&& block) {
  const std::size_t blocks = (n + kReductionBlock - 1) / kReductionBlock;
  std::vector<T> partial(blocks, T{});
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
  for (std::size_t b = 0; b < blocks; ++b)
    partial[b] = block(b * kReductionBlock, std::min(n, (b + 1) * kReductionBlock));
  T total{};
  for (const T& p : partial) total += p;
  return total;
}

// Sums term(i) for i in [0, n).
template <class T, class Term>
T deterministic_sum(std::size_t n, Term&& term) {
  return deterministic_block_sum<T>(n, [&](std::size_t begin, std::size_t end) {
    T s{};
    for (std::size_t i = begin; i < end; ++i) s += term(i);
    return s;
  });
}

}  // namespace quicksand
