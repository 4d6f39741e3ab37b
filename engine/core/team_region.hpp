// A parallel region only where there is a team to run it.
#pragma once

#include <omp.h>

#include <utility>

namespace quicksand {

// body() on a team of threads when `threaded` and more than one thread is allowed, else on this
// thread alone: libgomp makes and frees a team for a region of one thread too, 2% of a 2000-grain
// step on one thread. The barriers and worksharing constructs in body then bind to this thread.
template <class Body>
void team_region(bool threaded, Body&& body) {
  if (!threaded || omp_get_max_threads() < 2) {
    std::forward<Body>(body)();
    return;
  }
#pragma omp parallel
  body();
}

}  // namespace quicksand
