// The `quicksand` command: runs, checks and measures scenes and runs, plots and renders run
// directories, and runs the speed-accuracy study.
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "engine/io/checkpoint.hpp"
#include "engine/core/kernel_level.hpp"
#include "engine/core/team_choice.hpp"
#include "engine/core/format.hpp"
#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/random.hpp"
#include "engine/scene/resources.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene_setup.hpp"
#include "engine/core/saved_state.hpp"
#include "engine/protocol/run.hpp"
#include "engine/protocol/triaxial.hpp"
#include "apps/plot_command.hpp"
#ifdef QUICKSAND_HAS_MPI
#include "engine/mpi/mpi_comm.hpp"
#include "engine/mpi/mpi_files.hpp"
#endif
#include "apps/study_command.hpp"
#ifdef QUICKSAND_HAS_VTK
#include "apps/render_command.hpp"
#ifdef QUICKSAND_HAS_VIEWER
#include "apps/view_command.hpp"
#endif
#include "export/run_snapshots.hpp"
#ifdef QUICKSAND_HAS_CATALYST
#include "catalyst/catalyst_pipeline.hpp"
#endif
#include "render/run_reader.hpp"
#endif

namespace {

std::atomic<bool> stop_requested{false};
extern "C" void request_stop(int) { stop_requested = true; }

struct RunArgs {
  std::string scene, out = "out", restart, from;
  std::optional<std::uint64_t> seed;
  bool overwrite = false;
  std::string catalyst;  // a Catalyst script (docs/catalyst.md), handed the state every catalyst_every steps
  std::int64_t catalyst_every = 1000;
};

#ifdef QUICKSAND_HAS_CATALYST
// The Catalyst script on both stages' callbacks: a failing script stops the stage there.
void attach_catalyst(quicksand::catalyst::CatalystPipeline& catalyst, bool triaxial, std::int64_t every,
                     quicksand::RunOptions& options) {
  options.outputs.callback = [&catalyst, triaxial](quicksand::Simulation& s) {
    return catalyst.execute(s, triaxial ? "shear" : "run");
  };
  options.compression_outputs.callback = [&catalyst](quicksand::Simulation& s) {
    return catalyst.execute(s, "compression");
  };
  options.outputs.callback_interval = options.compression_outputs.callback_interval = every;
}
#endif

// The ranks mpirun started (null in one process). Only the first writes the run directory (each
// rank its snapshot pieces and its share of each checkpoint) and talks; the others step their
// share of the sample.
int run_command(const RunArgs& args, const quicksand::Comm* ranks) {
  const bool first = !ranks || ranks->rank() == 0;
  std::ostream null_log(nullptr);
  std::ostream& log = first ? std::cerr : null_log;
  const std::string& scene_path = args.scene;
  const std::string& out = args.out;
  const std::string& restart = args.restart;
  const std::string& from = args.from;
  try {  // a bad QUICKSAND_KERNEL or QUICKSAND_TEAM is bad input, said before anything is read or written
    quicksand::default_kernel_level();
    quicksand::team_always();
  } catch (const std::invalid_argument& e) {
    std::cerr << "quicksand: " << e.what() << "\n";
    return 2;
  }
  quicksand::Scene scene = quicksand::load_scene(scene_path);
  if (args.seed) scene.seed = *args.seed;
  if (!from.empty() && !scene.triaxial)
    throw quicksand::SceneError(scene_path + ": --from shears another run's compressed sample: "
                                "expected a triaxial scene ([compression] and [shear])");
  quicksand::RunOptions options;
  options.out_dir = out;
  if (!restart.empty()) options.restart = restart;
  options.progress = first && isatty(STDERR_FILENO) && !std::getenv("CI");
  options.ranks = ranks;
#ifdef QUICKSAND_HAS_MPI
  std::optional<quicksand::MpiFiles> files;  // the ranks write each checkpoint together
  if (ranks) options.collective_files = files.emplace(*ranks).collective();
#endif
  options.stop = &stop_requested;
  options.overwrite = args.overwrite;
#ifdef QUICKSAND_HAS_VTK
  // On every rank: each writes its piece of a snapshot.
  quicksand::vtk_export::RunSnapshots snapshots(out, options.restart);
  snapshots.attach(options);
#endif
#ifdef QUICKSAND_HAS_CATALYST
  std::optional<quicksand::catalyst::CatalystPipeline> catalyst;
  if (!args.catalyst.empty()) {
    try {  // bad input, said before any step
      if (args.catalyst_every < 1)
        throw std::invalid_argument("--catalyst-every: expected a number of steps >= 1, got " +
                                    std::to_string(args.catalyst_every));
      catalyst.emplace(args.catalyst);
    } catch (const std::invalid_argument& e) {
      std::cerr << "quicksand: " << e.what() << "\n";
      return 2;
    }
    attach_catalyst(*catalyst, scene.triaxial.has_value(), args.catalyst_every, options);
  }
#endif
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  const quicksand::RunResult r = quicksand::run(
      scene, options, from.empty() ? std::nullopt : std::optional<std::filesystem::path>(from), log);
#ifdef QUICKSAND_HAS_CATALYST
  if (catalyst && !catalyst->failure().empty()) {
    std::cerr << "quicksand: " << catalyst->failure() << "; " << r.message << "\n";
    return 2;
  }
#endif
  if (first)
    std::cout << "quicksand: " << r.message << " (" << r.seconds << " s)\n"
            << "output in " << out << "/: checkpoint.h5 (final state, resumable), grains.csv "
            << "(grains by id), series.csv and series.h5 (time series), run.json (resolved scene, "
            << "timing)"
#ifdef QUICKSAND_HAS_VTK
            << ", run.pvd (" << snapshots.run_snapshots() << " VTK snapshots in snapshots/)"
#endif
            << (scene.triaxial && from.empty() ? "; compression/ holds the compression stage" : "")
#ifdef QUICKSAND_HAS_VTK
            << (snapshots.compression_snapshots() > 0
                    ? " (" + std::to_string(snapshots.compression_snapshots()) + " VTK snapshots)"
                    : std::string())
#endif
            << "\n";
  switch (r.outcome) {
    case quicksand::RunOutcome::blew_up: return 3;
    case quicksand::RunOutcome::not_at_rest: return 4;
    case quicksand::RunOutcome::interrupted: return 130;
    case quicksand::RunOutcome::output_failed: return 5;
    case quicksand::RunOutcome::error: return 1;
    default: return 0;
  }
}

// A triaxial scene is checked as its compression stage (the shear starts from its result).
int check_command(const std::string& scene_path) {
  const quicksand::Scene loaded = quicksand::load_scene(scene_path);
  quicksand::check_memory(loaded);  // a triaxial scene's with the shear's pore water
  const quicksand::Scene scene = loaded.triaxial ? quicksand::stage_scenes(loaded).compression : loaded;
  quicksand::Simulation sim;
  quicksand::Rng rng(scene.seed);
  quicksand::pore::MeshReport report;
  const quicksand::StableStep stable = quicksand::set_up(scene, rng, sim, &report);
  if (scene.pore_water)
    std::cout << scene_path << ": pore water mesh: " << quicksand::summary(report) << "\n";
  std::cout << scene_path << ": valid; " << sim.grains.size() << " grains in a box of "
            << sim.box.length(0) << " x " << sim.box.length(1) << " x " << sim.box.length(2)
            << " m; stability limit dt_crit = " << stable.dt_crit << " s, dt = " << sim.dt
            << " s (" << sim.dt / stable.dt_crit << " of it)\n";
  return 0;
}

// A ratio, or why it has no value (a state without contacts has no stress to compare).
std::string ratio_text(double ratio, const char* undefined_because) {
  if (std::isfinite(ratio)) return (std::ostringstream() << ratio).str();
  return std::string("undefined (") + undefined_because + ")";
}

std::string homogeneity_text(const quicksand::Homogeneity& h) {
  if (!(h.whole > 0.0)) return "undefined (the sample carries no effective stress)";
  std::ostringstream text;
  text << "p' of the central cube (half the box's side) " << h.centre << " Pa = " << h.centre_ratio()
       << " of the whole sample's; over 3x3x3 windows (inset one grain diameter from the walls) p' "
       << "spreads " << ratio_text(h.window_spread(), "no stress in the windows") << " (std / mean), "
       << ratio_text(h.window_min() / h.window_mean(), "no stress in the windows") << " to "
       << ratio_text(h.window_max() / h.window_mean(), "no stress in the windows") << " of the mean "
       << h.window_mean() << " Pa; the band along the walls outside them " << h.band << " Pa = "
       << h.band_ratio() << " of the whole sample's";
  return text.str();
}

std::string mobilised_text(const quicksand::MobilisedContacts& m) {
  const auto share = [&](std::size_t n) {
    return std::to_string(n) + " (" + quicksand::digits(m.contacts ? 100.0 * n / m.contacts : 0.0) + "%)";
  };
  return "grain contacts at their caps: " + share(m.either) + " of " + std::to_string(m.contacts) +
         "; sliding (mu Fn) " + share(m.sliding) + ", rolling (eta mu Fn) " + share(m.rolling);
}

// The measurements of docs/physics.md section 4 of a checkpoint's state, for a look without ParaView.
int measure_command(const std::string& checkpoint) {
  const quicksand::SavedState saved = quicksand::read_checkpoint(checkpoint);
  quicksand::Simulation s;
  quicksand::restore_with_pore_water(s, saved);
  const Eigen::Matrix3d effective = quicksand::contact_stress(s, true), total = quicksand::wall_stress(s.box);
  const auto eff = quicksand::invariants(effective), tot = quicksand::invariants(total);
  const quicksand::Energies e = quicksand::energies(s);
  const quicksand::Coordination cn = quicksand::coordination(s);
  const Eigen::IOFormat rows(6, 0, " ", "\n", "    ");
  std::cout << checkpoint << ": step " << saved.step << ", time " << saved.time << " s, "
            << s.grains.size() << " grains\n"
            << "  effective stress (Christoffersen, wall contacts included), Pa:\n" << effective.format(rows)
            << "\n  total stress (walls), Pa:\n" << total.format(rows) << "\n"
            << "  p = " << tot.p << " Pa, q = " << tot.q << " Pa, p' = " << eff.p << " Pa, q' = " << eff.q
            << " Pa, u_b = " << quicksand::pore_measures(s).u_b << " Pa\n"
            << "  Cn = " << cn.cn << ", mechanical Cn = " << cn.cn_mech << " (" << cn.rattlers << " rattlers)\n"
            << "  " << mobilised_text(quicksand::mobilised_contacts(s)) << "\n"
            << "  E_kin = " << e.kinetic << " J (skeleton " << quicksand::skeleton_kinetic_energy(s)
            << " J), E_elastic = " << e.contact + e.wall << " J, unbalanced force ratio "
            << ratio_text(quicksand::unbalanced_force_ratio(s), "no contact force") << "\n";
  std::cout << "  stress from the walls' contact forces and where they act (average-stress theorem), Pa:\n"
            << quicksand::boundary_stress(s).format(rows) << "\n"
            << "  homogeneity: " << homogeneity_text(quicksand::homogeneity(s)) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef QUICKSAND_HAS_MPI
  const quicksand::LaunchedRanks launched(&argc, &argv);
  const quicksand::Comm* ranks = launched.comm();
#else
  // Without MPI the launcher's copies would each run the whole scene into one directory.
  const quicksand::Comm* ranks = nullptr;
  if (quicksand::launched_ranks() > 1) {
    std::cerr << "quicksand: started by a launcher (mpirun) as one of " << quicksand::launched_ranks()
              << " ranks, but this build has no "
              << "MPI (QUICKSAND_WITH_MPI, and MPI found at build time): the copies would all run the "
              << "same scene; run it without mpirun\n";
    return 2;
  }
#endif
  CLI::App app{"Quicksand: grain-scale simulation of soil liquefaction (DEM with pore water)"};
  app.require_subcommand(1);
  int threads = 0;
  app.add_option("-j,--threads", threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)");
  app.fallthrough();  // -j also after the subcommand: `quicksand run SCENE -j 2`

  auto* run = app.add_subcommand("run", "Run a scene file (TOML) and write its run directory");
  RunArgs run_args;
  std::string scene_path;
  run->add_option("scene", run_args.scene, "scene file (TOML), see scenes/ and docs/scenes.md")->required();
  run->add_option("-o,--output", run_args.out, "run directory to write (created if missing)");
  run->add_option("--restart", run_args.restart,
                  "continue from a checkpoint.h5 (its grains, contacts and walls; the scene's "
                  "material, walls' control and run settings)");

  run->add_option("--seed", run_args.seed, "replace the scene's seed (the same study on another sample)");
  run->add_option("--from", run_args.from,
                  "a triaxial scene: shear the compressed sample of this run directory instead of "
                  "compressing one (its seed, grains and compression must match the scene's)");
  run->add_flag("--overwrite", run_args.overwrite, "replace the run already in the output directory");
#ifdef QUICKSAND_HAS_CATALYST
  run->add_option("--catalyst", run_args.catalyst,
                  "a ParaView Catalyst script (docs/catalyst.md) handed the state in situ every "
                  "--catalyst-every steps of each stage, without files");
  run->add_option("--catalyst-every", run_args.catalyst_every, "steps between Catalyst calls (default 1000)");
#endif

  auto* check = app.add_subcommand("check", "Validate a scene file and print its grains, box and time step");
  check->add_option("scene", scene_path, "scene file (TOML)")->required();

  auto* measure = app.add_subcommand("measure", "Print a checkpoint's stresses, coordination and energies");
  std::string checkpoint;
  measure->add_option("checkpoint", checkpoint, "a checkpoint.h5")->required();

  auto* plot = app.add_subcommand("plot", "PNG plots of runs: q-p', p' and q, Cn and eps_v against eps_z");
  std::vector<std::string> plotted;
  std::string plot_dir = "plots";
  plot->add_option("runs", plotted, "run directories (DIR or DIR=LABEL for the legend)")->required();
  plot->add_option("-o,--output", plot_dir, "folder for the PNG files");

  auto* study = app.add_subcommand(
      "study", "Run a study of a triaxial scene: `study speed-accuracy --help` (cost against error, "
               "one knob at a time: dt, N, Nc, Kw, skin)");
  study->prefix_command();  // the study's own options (and --help) go to its script
  study->fallthrough(false);  // and so does -j after it: everything after `study` is the script's

#ifdef QUICKSAND_HAS_VTK
  quicksand::apps::RenderArgs render_args;
  auto* render = quicksand::apps::add_render_command(app, render_args);
#endif
#ifdef QUICKSAND_HAS_VIEWER
  quicksand::apps::ViewArgs view_args;
  auto* view = quicksand::apps::add_view_command(app, view_args);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; a bad command line is bad input, exit 2 as a bad scene (CLI11's
    // own codes, 105 or 106, are documented nowhere a user looks).
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (threads > 0) omp_set_num_threads(threads);
  // Every rank meets the same errors: the first says them.
  std::ostream null_err(nullptr);
  std::ostream& err = ranks && ranks->rank() > 0 ? null_err : std::cerr;
  try {
    if (run->parsed()) return run_command(run_args, ranks);
    if (ranks && ranks->rank() > 0) return 0;  // every command but `run` is the first rank's alone
    if (check->parsed()) return check_command(scene_path);
    if (measure->parsed()) return measure_command(checkpoint);
    if (plot->parsed()) return quicksand::apps::plot_command(plot_dir, plotted);
    if (study->parsed()) {
      std::vector<std::string> rest = study->remaining();
      if (rest.empty()) {
        err << "quicksand study: name the study: quicksand study speed-accuracy --help\n";
        return 2;
      }
      return quicksand::apps::study_command(rest.front(), {rest.begin() + 1, rest.end()});
    }
#ifdef QUICKSAND_HAS_VTK
    if (render->parsed()) return quicksand::apps::render_command(render_args, argc, argv);
#endif
#ifdef QUICKSAND_HAS_VIEWER
    if (view->parsed()) return quicksand::apps::view_command(view_args, argc, argv);
#endif
#ifdef QUICKSAND_HAS_VTK
  } catch (const quicksand::render::RunReadError& e) {
    err << "quicksand: " << e.what() << "\n";
    return 2;
#endif
  } catch (const quicksand::SceneError& e) {
    err << "quicksand: scene error: " << e.what() << "\n";
    return 2;
  } catch (const quicksand::RankFailure& e) {
    // Met by this rank alone: the others wait for it in a step's collectives, so it ends the job.
    std::cerr << "quicksand: " << e.what() << "\n";
    if (ranks) ranks->abort(1);
    return 1;
  } catch (const quicksand::DistributedRunError& e) {
    err << "quicksand: " << e.what() << "\n";
    return 2;
  } catch (const quicksand::RunDirectoryError& e) {
    err << "quicksand: " << e.what() << "\n";
    return 2;
  } catch (const quicksand::CheckpointError& e) {
    err << "quicksand: checkpoint error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    if (ranks && ranks->size() > 1) {
      // Not an error every rank met alike at set-up (those are above): the other ranks would wait
      // for this one in a step's collectives, so it ends the job; the last checkpoint stays.
      std::cerr << "quicksand: error on rank " << ranks->rank() << " of " << ranks->size() << ": " << e.what()
                << "\n";
      ranks->abort(1);
    }
    err << "quicksand: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
