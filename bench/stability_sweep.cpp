// Where the integrator really fails (issue 6, "Stability where methods fail"): the dense 5 kPa
// packing in fixed walls, run by the engine's own run loop (run_scene, with run.stability_study =
// true) at dt = f dt_crit for f on a grid from 0.05 to 5, then bisected between the last stable and
// the first unstable f. A run is stable when it completes its steps: the blow-up guard (overlap
// above limits.overlap_stop, the energy above limits.energy_growth times what the start and the
// walls supplied, or NaN) never fired. Dry, and with pore water at Kw = 10 and 100 MPa, Nc = 33
// and 3. Writes one CSV row per run; bench/plot_stability_sweep.py charts it.
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"
#include "stability_scene.hpp"

namespace {

namespace fs = std::filesystem;
using namespace quicksand;

struct Trial {
  double fraction = 0.0;  // dt / dt_crit
  double dt = 0.0, dt_crit = 0.0, dt_crit_dry = 0.0;
  bool stable = false;
  std::int64_t steps = 0;
  std::string message;
};

Trial run_at(const std::string& packing, const test::StabilityCase& c, double fraction,
             std::int64_t steps, const fs::path& dir) {
  RunOptions o;
  o.out_dir = dir;
  o.overwrite = true;
  std::ostringstream log;
  const RunResult r = run_scene(parse_scene(test::stability_scene(packing, c, fraction, steps), "sweep.toml"), o, log);
  std::ifstream in(dir / "run.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  Trial t;
  t.fraction = fraction;
  t.dt = j["run"]["dt"];
  t.dt_crit = j["run"]["dt_crit"];
  t.dt_crit_dry = j["run"]["dt_crit_contacts"];
  t.stable = r.outcome == RunOutcome::completed;
  t.steps = r.steps;
  t.message = r.message;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dt sweep: the real blow-up point of the integrator against dt_crit"};
  std::string packing = QUICKSAND_TEST_DATA "/packing5k_2000.txt";
  std::string csv = "stability_sweep.csv";
  std::int64_t steps = 3000;
  int threads = 1, bisections = 6;
  std::vector<std::string> only;
  app.add_option("--packing", packing, "packing file (x y z r, header Lx= Ly= Lz=)");
  app.add_option("--steps", steps, "steps per run")->check(CLI::PositiveNumber);
  app.add_option("--bisections", bisections, "bisection steps after the grid")->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads, "OpenMP threads")->check(CLI::PositiveNumber);
  app.add_option("--csv", csv, "output CSV");
  app.add_option("--cases", only, "configurations to run (default: all)")->delimiter(',');
  std::vector<double> grid = {0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0};
  app.add_option("--grid", grid, "dt / dt_crit values before the bisection (default 0.05 ... 5; "
                                 "a large packing may start at 1)")
      ->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  omp_set_num_threads(threads);
  packing = fs::absolute(packing).string();

  const fs::path dir = fs::temp_directory_path() / "quicksand-stability-sweep";
  std::ofstream out(csv);
  out << "configuration,kw,cells_per_part,phase,dt_over_dt_crit,dt,dt_crit,dt_crit_dry,stable,steps,"
         "message\n";
  out.precision(8);
  for (const test::StabilityCase& c : test::kStabilityCases) {
    if (!only.empty() && std::find(only.begin(), only.end(), c.name) == only.end()) continue;
    auto record = [&](const char* phase, const Trial& t) {
      out << c.name << ',' << (c.kw < 0 ? 0.0 : c.kw) << ',' << c.cells_per_part << ',' << phase
          << ',' << t.fraction << ',' << t.dt << ',' << t.dt_crit << ',' << t.dt_crit_dry << ','
          << t.stable << ',' << t.steps << ",\"" << t.message << "\"\n";
      out.flush();
    };
    double stable = 0.0, unstable = 0.0;  // bracket of the real limit, in dt / dt_crit
    Trial first;
    for (const double f : grid) {
      const Trial t = run_at(packing, c, f, steps, dir);
      record("grid", t);
      if (t.stable && unstable == 0.0) stable = f;
      if (!t.stable && unstable == 0.0) unstable = f;
      first = t;
    }
    for (int k = 0; k < bisections && unstable > 0.0; ++k) {
      const double mid = 0.5 * (stable + unstable);
      const Trial t = run_at(packing, c, mid, steps, dir);
      record("bisect", t);
      (t.stable ? stable : unstable) = mid;
    }
    std::printf("%-14s dt_crit %.4e s (dry %.4e s, ratio %.3f): stable up to %.3f dt_crit, blows up "
                "at %.3f dt_crit\n",
                c.name, first.dt_crit, first.dt_crit_dry, first.dt_crit / first.dt_crit_dry,
                stable, unstable);
    std::fflush(stdout);
  }
  fs::remove_all(dir);
  return 0;
}
