// The `quicksand` command: runs scenes (and, as the project grows, renders and analyses runs).
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>

#include "engine/checkpoint.hpp"
#include "engine/measure.hpp"
#include "engine/pore_stage.hpp"
#include "engine/random.hpp"
#include "engine/runner.hpp"
#include "engine/scene_setup.hpp"
#ifdef QUICKSAND_HAS_VTK
#include "apps/render_command.hpp"
#include "export/snapshot_writer.hpp"
#include "render/run_reader.hpp"
#endif

namespace {

std::atomic<bool> stop_requested{false};
extern "C" void request_stop(int) { stop_requested = true; }

int run_command(const std::string& scene_path, const std::string& out, const std::string& restart,
                bool overwrite) {
  const quicksand::Scene scene = quicksand::load_scene(scene_path);
  quicksand::RunOptions options;
  options.out_dir = out;
  if (!restart.empty()) options.restart = restart;
  options.progress = isatty(STDERR_FILENO) && !std::getenv("CI");
  options.stop = &stop_requested;
  options.overwrite = overwrite;
#ifdef QUICKSAND_HAS_VTK
  // A run continued in its own directory adds its snapshots to that directory's run.pvd.
  namespace fs = std::filesystem;
  const bool continues_here = !restart.empty() && fs::exists(restart) && fs::exists(out) &&
                              fs::equivalent(fs::absolute(restart).parent_path(), out);
  quicksand::vtk_export::SnapshotWriter snapshots(out, continues_here);
  options.snapshot_hook = [&](const quicksand::Simulation& s, const quicksand::Reference& r) {
    snapshots.write(s, r);
  };
#endif
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  const quicksand::RunResult r = quicksand::run_scene(scene, options, std::cerr);
  std::cout << "quicksand: " << r.message << " (" << r.seconds << " s)\n"
            << "output in " << out << "/: checkpoint.h5 (final state, resumable), grains.csv "
            << "(grains by id), series.csv (time series), run.json (resolved scene, timing)"
#ifdef QUICKSAND_HAS_VTK
            << ", run.pvd (" << snapshots.snapshots() << " VTK snapshots in snapshots/)"
#endif
            << "\n";
  if (r.outcome == quicksand::RunOutcome::blew_up) return 3;
  if (r.outcome == quicksand::RunOutcome::interrupted) return 130;
  return 0;
}

int check_command(const std::string& scene_path) {
  const quicksand::Scene scene = quicksand::load_scene(scene_path);
  quicksand::Simulation sim;
  quicksand::Rng rng(scene.seed);
  quicksand::build_state(scene, rng, sim);
  quicksand::apply_settings(scene, sim);
  // The run's order: the pore mesh is built on the sorted grains, and the stability limit
  // includes it.
  sim.prepare();
  if (scene.pore_water) {
    quicksand::pore::MeshReport report;
    sim.stages.push_back(quicksand::PoreStage::build(*scene.pore_water, sim.grains, &report));
    std::cout << scene_path << ": pore water mesh: " << quicksand::summary(report) << "\n";
  }
  const quicksand::StableStep stable = quicksand::apply_time_step(scene, sim);
  std::cout << scene_path << ": valid; " << sim.grains.size() << " grains in a box of "
            << sim.box.length(0) << " x " << sim.box.length(1) << " x " << sim.box.length(2)
            << " m; stability limit dt_crit = " << stable.dt_crit << " s, dt = " << sim.dt
            << " s (" << sim.dt / stable.dt_crit << " of it)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Quicksand: grain-scale simulation of soil liquefaction (DEM with pore water)"};
  app.require_subcommand(1);
  int threads = 0;
  app.add_option("-j,--threads", threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)");

  auto* run = app.add_subcommand("run", "Run a scene file (TOML) and write its run directory");
  std::string scene_path, out = "out", restart;
  run->add_option("scene", scene_path, "scene file (TOML), see scenes/ and the README")->required();
  run->add_option("-o,--output", out, "run directory to write (created if missing)");
  run->add_option("--restart", restart,
                  "continue from a checkpoint.h5 (its grains, contacts and walls; the scene's "
                  "material, walls' control and run settings)");

  bool overwrite = false;
  run->add_flag("--overwrite", overwrite, "replace the run already in the output directory");

  auto* check = app.add_subcommand("check", "Validate a scene file and print its grains, box and time step");
  check->add_option("scene", scene_path, "scene file (TOML)")->required();

#ifdef QUICKSAND_HAS_VTK
  quicksand::apps::RenderArgs render_args;
  auto* render = quicksand::apps::add_render_command(app, render_args);
#endif

  CLI11_PARSE(app, argc, argv);
  if (threads > 0) omp_set_num_threads(threads);
  try {
    if (run->parsed()) return run_command(scene_path, out, restart, overwrite);
    if (check->parsed()) return check_command(scene_path);
#ifdef QUICKSAND_HAS_VTK
    if (render->parsed()) return quicksand::apps::render_command(render_args, argc, argv);
  } catch (const quicksand::render::RunReadError& e) {
    std::cerr << "quicksand: " << e.what() << "\n";
    return 2;
#endif
  } catch (const quicksand::SceneError& e) {
    std::cerr << "quicksand: scene error: " << e.what() << "\n";
    return 2;
  } catch (const quicksand::RunDirectoryError& e) {
    std::cerr << "quicksand: " << e.what() << "\n";
    return 2;
  } catch (const quicksand::CheckpointError& e) {
    std::cerr << "quicksand: checkpoint error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "quicksand: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
