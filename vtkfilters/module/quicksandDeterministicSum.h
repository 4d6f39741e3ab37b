// Parallel sums whose value does not depend on the thread count or the SMP backend's
// scheduling: blocks of a fixed size are summed in parallel and then added in block order.
// The engine sums the same way (engine/core/reduce.hpp), so a filter and the engine agree to
// rounding on the same state, run after run.
#ifndef quicksandDeterministicSum_h
#define quicksandDeterministicSum_h

#include <algorithm>
#include <vector>

#include "vtkSMPTools.h"
#include "vtkType.h"

namespace quicksand::filters {
// Sum of term(i) for i in [0, n). Sum is default-constructible to zero and has +=.
template <class Sum, class Term>
Sum DeterministicSum(vtkIdType n, const Term& term) {
  constexpr vtkIdType block = 2048;
  const vtkIdType blocks = (n + block - 1) / block;
  std::vector<Sum> partial(static_cast<std::size_t>(blocks));
  vtkSMPTools::For(0, blocks, [&](vtkIdType first, vtkIdType last) {
    for (vtkIdType b = first; b < last; ++b) {
      Sum sum{};
      for (vtkIdType i = b * block, end = std::min(n, (b + 1) * block); i < end; ++i) {
        sum += term(i);
      }
      partial[static_cast<std::size_t>(b)] = sum;
    }
  });
  Sum total{};
  for (const Sum& sum : partial) {
    total += sum;
  }
  return total;
}
}  // namespace quicksand::filters

#endif
