// Google Benchmark micro benchmarks of the engine's hot parts, on the peers' dense 2000-grain
// packing (tests/data). Run: build/bench/quicksand_micro_benchmarks [--benchmark_filter=...].
// Benchmarks, not tests: they never fail.
#include <benchmark/benchmark.h>

#include "engine/core/contact_batch.hpp"
#include "engine/scene/packing_file.hpp"
#include "engine/core/simulation.hpp"

namespace {

using namespace quicksand;

Simulation packed(bool rolling) {
  const PackingFile file = read_packing(QUICKSAND_TEST_DATA "/packing5k_2000.txt");
  Simulation s;
  s.material = {1e6, 1e6, 0.2, 0.2, rolling ? 0.12 : 0.0, 1.0};
  double r_min = 1e300;
  for (std::size_t k = 0; k < file.grains.size(); ++k) {
    s.grains.add(static_cast<std::int64_t>(k), file.grains[k].position, file.grains[k].radius, 3000);
    r_min = std::min(r_min, file.grains[k].radius);
  }
  s.box = Box::around({}, *file.box);
  s.dt = 1e-7;
  s.skin = 0.1 * r_min;
  s.prepare();
  return s;
}

// One whole time step (kick, drift, contacts, walls, kick); items = grain-steps.
void BM_Step(benchmark::State& state) {
  Simulation s = packed(state.range(0) != 0);
  for (auto _ : state) s.advance();
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(s.grains.size()));
}
BENCHMARK(BM_Step)->Arg(0)->Arg(1)->ArgName("rolling");

// The contact law alone on full batches of touching pairs; items = pairs.
template <bool Rolling>
void BM_ContactBatch(benchmark::State& state) {
  ContactBatch<Rolling> batch;
  const ContactConstants c = ContactConstants::of({1e6, 1e6, 0.2, 0.2, 0.12, 1.0}, 1e-7);
  for (auto _ : state) {
    batch.size = 0;
    for (int k = 0; k < ContactBatch<Rolling>::kLanes; ++k)
      batch.add({0, 0, 0}, {1.3e-3 + 1e-6 * k, 1e-5, 0}, {1e-3, 0, 0}, {}, {0, 0, 5}, {}, 0.7e-3,
                0.6e-3, 1.5, {1e-8, 0, 1e-9}, {0, 1e-8, 0});
    batch.evaluate(c);
    benchmark::DoNotOptimize(batch.fx[0]);
  }
  state.SetItemsProcessed(state.iterations() * ContactBatch<Rolling>::kLanes);
}
BENCHMARK(BM_ContactBatch<false>);
BENCHMARK(BM_ContactBatch<true>);

// Relisting the contacts (cell grid, pairs, merge of the springs); items = grains.
void BM_Relist(benchmark::State& state) {
  Simulation s = packed(false);
  for (auto _ : state) s.relist();
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(s.grains.size()));
}
BENCHMARK(BM_Relist);

}  // namespace

BENCHMARK_MAIN();
