// Memory that runs out inside a step: every allocation a step makes, failing in turn, comes out of
// Simulation::advance as std::bad_alloc (which the run loop turns into outcome `error` with the
// last good state), never as std::terminate from inside an OpenMP region. This binary replaces
// the global operator new so that the n-th allocation from now on fails.
#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>

#include "engine/core/pore_water_term.hpp"
#include "engine/core/saved_state.hpp"
#include "engine/core/simulation.hpp"
#include "engine_test_support.hpp"

namespace {

std::atomic<long> countdown{-1};  // allocations left before one fails; -1: none fails
std::atomic<long> made{0};        // allocations so far

void* allocate(std::size_t bytes, std::size_t alignment) {
  made.fetch_add(1, std::memory_order_relaxed);
  if (countdown.load(std::memory_order_relaxed) >= 0 && countdown.fetch_sub(1) == 0) throw std::bad_alloc();
  if (bytes == 0) bytes = 1;
  void* p = alignment > alignof(std::max_align_t) ? std::aligned_alloc(alignment, (bytes + alignment - 1) / alignment * alignment)
                                                  : std::malloc(bytes);
  if (!p) throw std::bad_alloc();
  return p;
}

}  // namespace

void* operator new(std::size_t bytes) { return allocate(bytes, 0); }
void* operator new[](std::size_t bytes) { return allocate(bytes, 0); }
void* operator new(std::size_t bytes, std::align_val_t a) { return allocate(bytes, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t bytes, std::align_val_t a) { return allocate(bytes, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace quicksand {
namespace {

enum class Path { plain, affine, wet };

// 600 grains of the dense packing in motion (it relists within the steps below), rolling resistance, the top
// wall a servo (affine: every wall, the box stretched), with pore water for `wet`; its state.
SavedState moving_packing(Path path) {
  Simulation s;
  s.threaded_from = 0;
  test::load_packing(s, test::paper_material(/*mu=*/0.2, /*e=*/0.2, /*beta=*/0.12), 0.3);
  Grains kept;  // 600 of them: two reduction blocks, and every failing allocation tried in seconds
  for (std::size_t i = 0; i < 600; ++i) kept.add(s.grains.id[i], s.grains.position[i], s.grains.radius[i], test::kDensity);
  s.grains = kept;
  for (Wall& wall : s.box.walls) {
    if (path != Path::affine && &wall != &s.box.walls[kZMax]) continue;
    wall.control = WallControl::servo;
    wall.target_stress = 5.0e3;
  }
  s.box.servo.max_speed = 1e-4 * test::min_radius(s.grains) / s.dt;
  s.box.affine = path == Path::affine;
  s.prepare();
  if (path == Path::wet) s.force_terms.push_back(PoreWaterTerm::build({1e7, 33, 1}, s.grains, s.box, nullptr));
  test::randomise_velocities(s.grains, 30.0, 30.0 / 0.6e-3, 4242);  // a relist every few steps
  s.refresh_forces();
  for (int k = 0; k < 20; ++k) s.advance();  // past the first steps' growth of the lists
  return capture(s, "");
}

constexpr int kSteps = 8;

// kSteps steps of `saved` on a team of two, the allocation numbered `failing` (from the first
// step's) failing (-1: none); how many allocations the steps made, or -1 when one threw.
// `relists`: how many of the steps relisted.
long steps_allocating(const SavedState& saved, Path path, long failing, int* relists = nullptr) {
  Simulation s;
  restore_with_pore_water(s, saved);
  s.threaded_from = 0;
  s.box.affine = path == Path::affine;
  const long before = made.load();
  countdown = failing;
  try {
    for (int k = 0; k < kSteps; ++k)
      if (s.advance().relisted && relists) ++*relists;
  } catch (const std::bad_alloc&) {
    countdown = -1;
    return -1;
  }
  countdown = -1;
  return made.load() - before;
}

TEST(AllocationFailure, InsideAStepIsAnExceptionNotATermination) {
  const int saved_threads = omp_get_max_threads();
  omp_set_num_threads(2);
  for (const Path path : {Path::plain, Path::affine, Path::wet}) {
    const std::string name = path == Path::plain ? "plain" : path == Path::affine ? "affine" : "wet";
    const SavedState state = moving_packing(path);
    int relists = 0;
    const long allocations = steps_allocating(state, path, -1, &relists);
    ASSERT_GT(relists, 0) << name << ": no relist in the steps (its allocations untested)";
    ASSERT_GT(allocations, 0) << name;
    for (long n = 0; n < allocations; ++n)
      EXPECT_EQ(steps_allocating(state, path, n), -1) << name << ": allocation " << n << " of " << allocations
                                                       << " failed and the steps went on";
    std::printf("%s: %ld allocations in %d steps (%d relists), each failing alone came out as std::bad_alloc\n",
                name.c_str(), allocations, kSteps, relists);
  }
  omp_set_num_threads(saved_threads);
}

}  // namespace
}  // namespace quicksand
