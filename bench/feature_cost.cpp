// "Features a scene does not enable cost nothing" (issue 6), measured in one process, the variants
// interleaved round by round so a busy neighbour slows them all alike; medians over the rounds.
// - A dry scene never triangulates: the pore meshes built by a dry run_scene (0) against a wet one.
// - Rolling resistance off against on: the bare step loop (Simulation::advance) on the same state.
// - No output work between output steps: run_scene with a series row every 1000 steps against one
//   with rows only at the start and the end, and both against the bare step loop of the same scene
//   (what the run loop's guard and bookkeeping add). Dry and with pore water (Kw 10 MPa, Nc 33).
// - What one series row and one guard check (energy, last-good copy) cost, in steps: noise-robust
//   figures for the same question.
// The scene: the dense 5 kPa packing in fixed walls, Table I material, dt = 1e-7 s (the peers').
// Benchmarks, not tests: it prints and never fails.
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/measure.hpp"
#include "engine/pore/pore_mesh.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"
#include "engine/scene/scene_setup.hpp"
#include "engine/io/series.hpp"
#include "engine/core/saved_state.hpp"

namespace {

namespace fs = std::filesystem;
using namespace quicksand;
using Clock = std::chrono::steady_clock;

std::string scene_text(const std::string& packing, std::int64_t steps, bool rolling,
                       std::int64_t interval, bool pore) {
  std::ostringstream s;
  s << "[grains]\nfile = \"" << packing << "\"\n[material]\nrolling_stiffness = "
    << (rolling ? 0.12 : 0.0) << "\n[run]\nsteps = " << steps << "\ndt = 1e-7\n"
    << "[output]\ninterval = " << interval << "\n";
  if (pore) s << "[pore_water]\nkw = 10e6\ncells_per_part = 33\n";
  return s.str();
}

double seconds_of(const std::function<void()>& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The scene's state, set up as run_scene sets it up, with its pore water.
void prepare(const Scene& scene, Simulation& sim) {
  Rng rng(scene.seed);
  set_up(scene, rng, sim);
}

// The timed loop of the scene's steps (set-up not timed).
double bare_loop(const Scene& scene) {
  Simulation sim;
  prepare(scene, sim);
  return seconds_of([&] {
    for (std::int64_t k = 0; k < scene.steps; ++k) sim.advance();
  });
}

// What the run loop does besides stepping, each timed over `calls` calls on the prepared state, in
// seconds per call: a series row (every output.interval steps) and the guard's energy check with
// its last-good copy (every limits.check_interval steps).
struct Bookkeeping {
  double step = 0.0, series_row = 0.0, guard = 0.0;
};
Bookkeeping bookkeeping(const Scene& scene, const fs::path& dir, int calls) {
  Simulation sim;
  prepare(scene, sim);
  fs::create_directories(dir);
  SeriesWriter series(dir, std::nullopt);
  Bookkeeping b;
  b.step = seconds_of([&] {
    for (int k = 0; k < calls; ++k) sim.advance();
  }) / calls;
  b.series_row = seconds_of([&] {
    for (int k = 0; k < calls; ++k) series.write(measure_row(sim));
  }) / calls;
  double sink = 0.0;
  b.guard = seconds_of([&] {
    for (int k = 0; k < calls; ++k) {
      sink += energies(sim).total();
      sink += static_cast<double>(capture(sim, "").grains.size());
    }
  }) / calls;
  return sink > 0.0 ? b : Bookkeeping{};
}

// run_scene's own loop time (RunResult::seconds includes the set-up and the final files, the same
// for both output settings), and the pore meshes it built.
struct RunCost {
  double seconds = 0.0;
  std::size_t meshes = 0;
};
RunCost run_cost(const Scene& scene, const fs::path& dir) {
  RunOptions o;
  o.out_dir = dir;
  o.overwrite = true;
  std::ostringstream log;
  const std::size_t before = pore::pore_meshes_built();
  const RunResult r = run_scene(scene, o, log);
  return {r.seconds, pore::pore_meshes_built() - before};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Cost of the features a scene does not enable"};
  std::string packing = QUICKSAND_TEST_DATA "/packing5k_2000.txt";
  std::int64_t steps = 5000;
  int rounds = 5, threads = 1;
  app.add_option("--packing", packing, "packing file (x y z r, header Lx= Ly= Lz=)");
  app.add_option("--steps", steps, "steps per run")->check(CLI::PositiveNumber);
  app.add_option("--rounds", rounds, "interleaved rounds (medians over them)")->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "OpenMP threads")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  omp_set_num_threads(threads);
  packing = fs::absolute(packing).string();
  const fs::path dir = fs::temp_directory_path() / "quicksand-feature-cost";

  auto scene = [&](bool rolling, std::int64_t interval, bool pore) {
    return parse_scene(scene_text(packing, steps, rolling, interval, pore), "feature_cost.toml");
  };
  const Scene rolling_off = scene(false, steps, false), rolling_on = scene(true, steps, false);
  const Scene dry_rows = scene(false, 1000, false);
  const Scene wet_quiet = scene(false, steps, true), wet_rows = scene(false, 1000, true);

  std::map<std::string, std::vector<double>> t;
  std::size_t dry_meshes = 0, wet_meshes = 0;
  for (int r = 0; r < rounds; ++r) {
    t["bare loop, rolling off"].push_back(bare_loop(rolling_off));
    t["bare loop, rolling on"].push_back(bare_loop(rolling_on));
    const RunCost quiet = run_cost(rolling_off, dir), rows = run_cost(dry_rows, dir);
    t["run, dry, no output between"].push_back(quiet.seconds);
    t["run, dry, output every 1000"].push_back(rows.seconds);
    const RunCost wet_q = run_cost(wet_quiet, dir), wet_r = run_cost(wet_rows, dir);
    t["run, wet, no output between"].push_back(wet_q.seconds);
    t["run, wet, output every 1000"].push_back(wet_r.seconds);
    dry_meshes += quiet.meshes + rows.meshes;
    wet_meshes += wet_q.meshes + wet_r.meshes;
  }
  std::map<std::string, std::vector<Bookkeeping>> extras;
  for (int r = 0; r < rounds; ++r) {
    extras["dry"].push_back(bookkeeping(rolling_off, dir, 200));
    extras["wet"].push_back(bookkeeping(wet_quiet, dir, 200));
  }
  fs::remove_all(dir);

  std::printf("%lld steps, %d rounds, %d thread(s), %s\n", static_cast<long long>(steps), rounds,
              threads, packing.c_str());
  std::printf("pore meshes built: %zu by %d dry runs, %zu by %d wet runs\n", dry_meshes,
              2 * rounds, wet_meshes, 2 * rounds);
  for (const auto& [name, v] : t)
    std::printf("%-30s median %.4f s (min %.4f, max %.4f), %.2f us/step\n", name.c_str(),
                median(v), *std::min_element(v.begin(), v.end()),
                *std::max_element(v.begin(), v.end()), 1e6 * median(v) / steps);
  // Per-round ratios: both sides of one round ran back to back, under the same load.
  auto ratio = [&](const char* a, const char* b) {
    std::vector<double> q;
    for (int r = 0; r < rounds; ++r) q.push_back(t[a][r] / t[b][r]);
    std::printf("%s / %s: median %.3f (per round %.3f-%.3f)\n", a, b, median(q),
                *std::min_element(q.begin(), q.end()), *std::max_element(q.begin(), q.end()));
  };
  ratio("bare loop, rolling off", "bare loop, rolling on");
  ratio("run, dry, output every 1000", "run, dry, no output between");
  ratio("run, wet, output every 1000", "run, wet, no output between");
  ratio("run, dry, no output between", "bare loop, rolling off");
  // Medians of the per-round costs, and what they add at the default intervals.
  for (const auto& [name, v] : extras) {
    std::vector<double> step, row, guard;
    for (const Bookkeeping& k : v) {
      step.push_back(k.step);
      row.push_back(k.series_row / k.step);
      guard.push_back(k.guard / k.step);
    }
    std::printf("%s: a step %.1f us; a series row costs %.2f steps (%.3f%% at interval 1000), the "
                "guard's check and last-good copy %.2f steps (%.2f%% at check_interval 100)\n",
                name.c_str(), 1e6 * median(step), median(row), 0.1 * median(row), median(guard),
                median(guard));
  }
  return 0;
}
