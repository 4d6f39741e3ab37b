#include "engine/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numeric>
#include <ostream>
#include <sstream>

#include "engine/atomic_file.hpp"
#include "engine/checkpoint.hpp"
#include "engine/measure.hpp"
#include "engine/pore_water_term.hpp"
#include "engine/random.hpp"
#include "engine/run_files.hpp"
#include "engine/scene_setup.hpp"
#include "engine/series.hpp"

namespace quicksand {
namespace {

using Clock = std::chrono::steady_clock;

nlohmann::json describe(const Scene& sc, const Simulation& s, const StableStep& stable) {
  nlohmann::json j;
  j["scene_file"] = sc.path;
  j["seed"] = sc.seed;
  const GrainSource& g = sc.grains;
  j["grains"] = {{"source", g.kind == GrainSource::Kind::generate ? "generate"
                            : g.kind == GrainSource::Kind::file   ? "file"
                                                                  : "list"},
                 {"count", s.grains.size()}, {"density", g.density},
                 {"radius", {g.radius_min, g.radius_max}}, {"solid_fraction", g.solid_fraction},
                 {"file", g.file}, {"fixed", g.fixed}, {"max_initial_overlap", g.max_initial_overlap}};
  const Material& m = s.material;
  j["material"] = {{"kn", m.kn}, {"kt", m.kt}, {"mu", m.mu}, {"restitution", m.restitution},
                   {"rolling_stiffness", m.rolling_stiffness}, {"rolling_friction", m.rolling_friction}};
  for (int w = 0; w < Box::kWalls; ++w) {
    const Wall& wall = s.box.walls[w];
    j["walls"][Box::name(w)] = {{"control", to_string(wall.control)}, {"position", wall.position},
                                {"target_stress", wall.target_stress}, {"inward_speed", wall.inward_speed},
                                {"velocity", wall.velocity}, {"ramp_acceleration", wall.acceleration}};
  }
  j["box"] = {{"reference_length", s.box.reference_length},
              {"length", {s.box.length(0), s.box.length(1), s.box.length(2)}}};
  j["walls"]["servo_gain"] = s.box.servo.gain;
  j["walls"]["servo_max_speed"] = s.box.servo.max_speed;
  j["walls"]["affine"] = s.box.affine;
  j["run"] = {{"dt", s.dt}, {"dt_crit", stable.dt_crit}, {"dt_over_dt_crit", s.dt / stable.dt_crit},
              {"dt_crit_contacts", stable_step(s.grains, s.material).dt_crit},
              {"stability_study", sc.stability_study}, {"steps", sc.steps},
              {"until", sc.until.name()}, {"axial_strain", sc.until.axial_strain}, {"skin", s.skin}, {"damping", sc.damping},
              {"equilibrium", {{"stress_tolerance", sc.equilibrium.stress_tolerance},
                               {"unbalanced", sc.equilibrium.unbalanced},
                               {"kinetic_ratio", sc.equilibrium.kinetic_ratio}}}};
  j["output"] = {{"interval", sc.output_interval}, {"checkpoint_interval", sc.checkpoint_interval},
                 {"snapshot_interval", sc.snapshot_interval}};
  j["limits"] = {{"overlap_warn", sc.overlap_warn}, {"overlap_stop", sc.overlap_stop},
                 {"energy_growth", sc.energy_growth}, {"check_interval", sc.check_interval}};
  return j;
}

nlohmann::json describe(const Homogeneity& h) {
  return {{"p_eff", h.whole}, {"p_eff_centre", h.centre}, {"centre_ratio", h.centre_ratio()},
          {"window_p_eff", h.windows}, {"window_spread", h.window_spread()},
          {"window_min_ratio", h.window_min() / h.window_mean()},
          {"window_max_ratio", h.window_max() / h.window_mean()}};
}

// Every servo wall within the stress tolerance of its target.
bool stress_reached(const Simulation& s, const EquilibriumCriteria& c) {
  for (int w = 0; w < Box::kWalls; ++w) {
    const Wall& wall = s.box.walls[w];
    if (wall.control == WallControl::servo &&
        std::abs(s.box.stress(w) - wall.target_stress) > c.stress_tolerance * wall.target_stress)
      return false;
  }
  return true;
}

// Whether the servo walls hold what they control: their own stress, or in an affine step the
// sample's mean stress (Box::hold_sample_stress), which the walls' reaches only once it is at rest.
bool servo_holds(const Simulation& s, const EquilibriumCriteria& c) {
  if (!s.box.affine) return stress_reached(s, c);
  const ServoAxes servo = s.box.servo_axes();
  if (servo.axes == 0) return true;
  return std::abs(servo.mean_excess(sample_response(s))) <= c.stress_tolerance * servo.mean_target;
}

// [run] damping (Simulation::damping) acts from the first check at which the servo holds its
// stress: the squeeze of a loose cloud is not slowed, nor its structure changed, only the
// settling of the packing it makes. Checked on the absolute step, so a restart switches it on
// where the uninterrupted run would.
void settle(Simulation& s, const Scene& scene, std::ostream& log) {
  if (scene.damping <= 0.0 || s.damping > 0.0 || !servo_holds(s, scene.equilibrium)) return;
  s.damping = scene.damping;
  log << "quicksand: the " << (s.box.affine ? "sample holds its" : "walls hold their") << " stress at step "
      << s.step << ": damping " << s.damping << " /s from now on\n";
}

bool at_equilibrium(const Simulation& s, const EquilibriumCriteria& c, const Energies& e) {
  if (!stress_reached(s, c)) return false;
  const double elastic = e.contact + e.wall;
  return elastic > 0.0 && skeleton_kinetic_energy(s) < c.kinetic_ratio * elastic &&
         unbalanced_force_ratio(s) < c.unbalanced;
}

std::string digits(double v, int precision = 3) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

// What ends the run, for the log: "until eps_z = 0.01", "until at rest, at most 3000000 steps".
std::string stop_condition(const Scene& scene) {
  const std::string most = scene.steps == Scene::kNoStepLimit ? "" : std::to_string(scene.steps) + " steps";
  switch (scene.until.kind) {
    case StopCondition::Kind::axial_strain:
      return "until eps_z = " + digits(scene.until.axial_strain) + (most.empty() ? "" : ", at most " + most);
    case StopCondition::Kind::equilibrium:
      return "until at rest, at most " + most;
    case StopCondition::Kind::steps:
      break;
  }
  return most;
}

// Which of the at-rest criteria a state misses, with its value and limit, and what to do.
std::string rest_report(const Simulation& s, const Scene& scene) {
  const EquilibriumCriteria& c = scene.equilibrium;
  double worst = 0.0;
  for (int w = 0; w < Box::kWalls; ++w) {
    const Wall& wall = s.box.walls[w];
    if (wall.control == WallControl::servo && wall.target_stress > 0.0)
      worst = std::max(worst, std::abs(s.box.stress(w) / wall.target_stress - 1.0));
  }
  const Energies e = energies(s);
  const double elastic = e.contact + e.wall;
  const double kinetic = skeleton_kinetic_energy(s) / elastic;
  const double unbalanced = unbalanced_force_ratio(s);
  std::string out = "not at rest: walls within " + digits(100 * worst) + "% of their targets (limit " +
                    digits(100 * c.stress_tolerance) + "%), ";
  if (!(elastic > 0.0)) return out + "no contact carries load yet";
  out += "unbalanced force ratio " + digits(unbalanced) + " (limit " + digits(c.unbalanced) +
         "), kinetic energy of the load-carrying grains " + digits(kinetic) + " of the elastic (limit " +
         digits(c.kinetic_ratio) + ")";
  if (kinetic >= c.kinetic_ratio)
    out += std::string("; grains in light contact lose their spin only by sliding: a settling ") +
           "damping (" + (scene.damping > 0.0 ? "higher than " + digits(scene.damping) + " /s" : "e.g. 1e4 /s") +
           ", [run] damping, or [compression] damping in a triaxial scene) brings such a sample to rest";
  return out;
}

struct PoreWaterSetup {
  nlohmann::json info;          // run.json's "pore_water"; null for a dry run
  bool changed_forces = false;  // the state's forces were computed without (or with another) stage
};

// A restart continues the checkpoint's pore water exactly as it was built.
void check_continuation(const Scene& scene, const PoreWaterRecord& stored) {
  const PoreWaterSpec& spec = *scene.pore_water;
  auto refuse = [&](const std::string& key, const std::string& kept, const std::string& asked) {
    throw SceneError(scene.path + ": key 'pore_water." + key + "': expected the checkpoint's " +
                     kept + ", got " + asked + ": a restart continues the checkpoint's pore " +
                     "water as it was built (a new mesh or partition would act as a drainage " +
                     "event, docs/physics.md section 3); start from a dry run's checkpoint to build "
                     "another");
  };
  auto same = [&](const std::string& key, double asked, double kept) {
    if (asked != kept) refuse(key, digits(kept, 6), digits(asked, 6));
  };
  same("kw", spec.kw, stored.kw);
  same("cells_per_part", spec.cells_per_part, stored.cells_per_part);
  same("seed", spec.seed, stored.seed);
  const bool layer = stored.layer_reference_volume.has_value();
  auto word = [](bool b) { return std::string(b ? "true" : "false"); };
  if (spec.boundary_layer != layer) refuse("boundary_layer", word(layer), word(spec.boundary_layer));
}

// The scene's pore water, on grains in their final order: the checkpoint's mesh when it has one
// (never rebuilt on restart), else one built from the current centres.
PoreWaterSetup attach_pore_water(const Scene& scene, std::optional<PoreWaterRecord> stored,
                                 Simulation& sim, std::ostream& log) {
  PoreWaterSetup out;
  if (!scene.pore_water) {
    if (stored) {
      log << "quicksand: the scene has no [pore_water]: the checkpoint's pore water is dropped "
             "(drained from here on)\n";
      out.changed_forces = true;
    }
    return out;
  }
  const PoreWaterSpec& spec = *scene.pore_water;
  const bool continued = stored.has_value();
  if (continued) {
    check_continuation(scene, *stored);
    sim.force_terms.push_back(std::make_unique<PoreWaterTerm>(std::move(*stored), sim.grains, sim.box));
    out.info["source"] = "checkpoint";
  } else {
    pore::MeshReport r;
    sim.force_terms.push_back(PoreWaterTerm::build(spec, sim.grains, sim.box, &r));
    log << "quicksand: pore water mesh: " << summary(r) << "\n";
    out.info = {{"source", "built"}, {"slivers", r.n_slivers},
                {"min_relative_volume", r.min_relative_volume},
                {"cells_per_part_mean", r.cells_per_part_mean},
                {"cells_per_part_std", r.cells_per_part_std},
                {"fragments_moved", r.fragments_moved}, {"tiny_parts_merged", r.tiny_parts_merged},
                {"triangulation_seconds", r.triangulation_seconds},
                {"partition_seconds", r.partition_seconds},
                {"seconds", r.triangulation_seconds + r.partition_seconds}};
    out.changed_forces = true;
  }
  const PoreWaterTerm& stage = *find_pore_water(sim);
  out.info.update({{"kw", spec.kw}, {"cells_per_part", spec.cells_per_part}, {"seed", spec.seed},
                   {"build", "start"}, {"boundary_layer", spec.boundary_layer},
                   {"layer_reference_volume", stage.constraint().layer_reference_volume()},
                   {"cells", stage.constraint().n_cells()},
                   {"parts", stage.constraint().n_parts()},
                   {"stiffness_over_mass", stage.max_stiffness_over_mass(sim.grains)}});
  log << "quicksand: pore water: Kw = " << spec.kw << " Pa, " << stage.constraint().n_cells()
      << " cells in " << stage.constraint().n_parts() << " parts"
      << (continued ? ", continued from the checkpoint" : "") << "\n";
  return out;
}

// A write that failed stops the run (a blow-up stays the outcome): the message says which and
// where to resume from.
void report_output_failure(const RunFiles& files, std::int64_t step, RunResult& result) {
  const std::string resume = "resume with --restart " + files.checkpoint_path().string();
  if (result.outcome == RunOutcome::blew_up) {
    result.message += "; " + files.failure();
    return;
  }
  result.outcome = RunOutcome::output_failed;
  const auto checkpoint = files.checkpoint_step();
  result.message = files.failure() + "; the run stopped at step " + std::to_string(step) + ": " +
                   (checkpoint ? resume + " (its state of step " + std::to_string(*checkpoint) + ")"
                               : "no checkpoint could be written");
}

}  // namespace

std::string to_string(RunOutcome o) {
  switch (o) {
    case RunOutcome::completed: return "completed";
    case RunOutcome::equilibrium: return "equilibrium";
    case RunOutcome::blew_up: return "blew_up";
    case RunOutcome::interrupted: return "interrupted";
    case RunOutcome::axial_strain: return "axial_strain";
    case RunOutcome::not_at_rest: return "not_at_rest";
    case RunOutcome::output_failed: return "output_failed";
  }
  return "?";
}

bool continues_run(const std::filesystem::path& checkpoint, const std::filesystem::path& run_dir) {
  namespace fs = std::filesystem;
  return fs::exists(checkpoint) && fs::exists(run_dir) &&
         fs::equivalent(fs::absolute(checkpoint).parent_path(), fs::absolute(run_dir));
}

RunResult run_scene(const Scene& scene, const RunOptions& options, std::ostream& log) {
  namespace fs = std::filesystem;
  // A run that continues its own directory's checkpoint is the same stage going on: it keeps the
  // stage's reference box and appends to its series. From any other checkpoint a new stage starts.
  const bool continuation = options.restart && continues_run(*options.restart, options.out_dir);
  if (!options.overwrite && fs::exists(options.out_dir / "run.json")) {
    if (!continuation)
      throw RunDirectoryError(options.out_dir.string() + " holds a run already (run.json): expected "
                              "a new directory, its own checkpoint to continue (--restart " +
                              (options.out_dir / "checkpoint.h5").string() + "), or --overwrite");
  }
  const auto started = Clock::now();
  Simulation sim;
  Rng rng(scene.seed);
  bool refresh = true;
  bool stored_affine = false;  // whether the restored forces were made under an affine stretch
  std::optional<PoreWaterRecord> stored_pore;
  std::optional<StageOrigin> origin;  // a continuation's, from its checkpoint; else set below
  if (options.restart) {
    SavedState saved = read_checkpoint(options.restart->string());
    restore(sim, saved);
    stored_affine = saved.box.affine;
    if (continuation) origin = saved.stage;
    else sim.box.set_reference();
    rng.set_state(saved.rng_state);
    stored_pore = std::move(saved.pore_water);
    // The damping stays on where it was (with the scene's rate; see settle()).
    sim.damping = saved.damping > 0.0 ? scene.damping : 0.0;
    // A continuation with the same material and damping keeps the stored forces, so it is
    // bit-identical; a new stage (another material) evaluates them anew.
    const Material& a = saved.material;
    const Material& b = scene.material;
    // (The wall dashpot reads the grains' motion relative to an affine stretch: a change of
    // method changes the forces too.)
    refresh = !(a.kn == b.kn && a.kt == b.kt && a.mu == b.mu && a.restitution == b.restitution &&
                a.rolling_stiffness == b.rolling_stiffness && a.rolling_friction == b.rolling_friction &&
                saved.damping == sim.damping && scene.affine == stored_affine);
  } else {
    build_state(scene, rng, sim);
  }
  const ServoSettings stored_servo = sim.box.servo;
  apply_settings(scene, sim);
  if (options.restart) {
    sim.relist();  // the skin or material may differ from the checkpoint's; springs carry over
  } else {
    sim.prepare();  // sorts the grains: the pore mesh below holds their final local indices
    refresh = false;
  }
  // Pore water after the grains have their final order and before the time step, whose stability
  // limit includes the pore stiffness.
  const PoreWaterSetup pore = attach_pore_water(scene, std::move(stored_pore), sim, log);
  if (refresh || pore.changed_forces) sim.refresh_forces();
  const StableStep stable = apply_time_step(scene, sim);
  // The servo's default speed cap follows the box a run starts with: a continuation keeps it.
  if (options.restart && scene.servo.max_speed == 0.0)
    sim.box.servo.max_speed = stored_servo.max_speed;

  if (!origin) origin = StageOrigin{sim.step, energies(sim).total() - sim.wall_work};
  const std::int64_t start = origin->start_step;
  // The output grids are counted from the stage's start, so a continuation writes what the
  // uninterrupted stage writes; snapshots fall on multiples of the absolute step.
  const std::int64_t interval =
      scene.output_interval ? scene.output_interval : std::max<std::int64_t>(1, scene.steps / 100);
  auto series_due = [&] {
    const std::int64_t n = sim.step - start;
    return n % interval == 0 || n == scene.steps;
  };
  auto snapshot_due = [&](std::int64_t step) {
    return scene.snapshot_interval && (step == start || step % scene.snapshot_interval == 0);
  };

  // A continuation first cuts its outputs back to the checkpoint (a killed run wrote past it).
  RunFiles files(options.out_dir, options.outputs,
                 continuation ? std::optional(SeriesResume{sim.step, series_due()}) : std::nullopt);
  if (continuation) files.resume_snapshots(sim, sim.time, snapshot_due(sim.step));
  else files.row(sim);

  log << "quicksand: " << sim.grains.size() << " grains, dt = " << sim.dt << " s ("
      << digits(sim.dt / stable.dt_crit) << " of the stability limit " << stable.dt_crit
      << " s), " << stop_condition(scene) << "\n";

  InversionWatch inversions(sim);  // the first inverted pore cell is reported once (pore_water_term.hpp)
  auto checkpoint_state = [&] {
    SavedState saved = capture(sim, rng.state());
    saved.stage = *origin;
    return saved;
  };
  SavedState last_good = checkpoint_state();
  RunResult result;
  bool warned = false;
  auto last_progress = Clock::now();
  const std::int64_t first = sim.step;  // this invocation's, for its speed
  const double eps_z0 = axial_strain(sim.box);
  auto blow_up = [&](const std::string& why) {
    result.outcome = RunOutcome::blew_up;
    result.message = "the run blew up at step " + std::to_string(sim.step) + ": " + why +
                     ". The last good state (step " + std::to_string(last_good.step) +
                     ") is in " + files.checkpoint_path().string() +
                     "; lower run.dt or run.dt_safety";
  };

  if (!continuation && scene.snapshot_interval) files.snapshot(sim);

  while (sim.step - start < scene.steps && !files.failed()) {
    const StepReport& rep = sim.advance();
    const std::int64_t k = sim.step - start;  // the stage's step count
    const double overlap = rep.contacts.max_overlap_ratio;
    if (!(overlap <= scene.overlap_stop)) {
      blow_up("an overlap reached " + digits(overlap) + " of the smaller radius (limits.overlap_stop = " +
              digits(scene.overlap_stop) + ")");
      break;
    }
    if (overlap > scene.overlap_warn && !warned) {
      log << "quicksand: warning: at step " << sim.step << " an overlap reached " << digits(overlap)
          << " of the smaller radius (limits.overlap_warn = " << scene.overlap_warn
          << "), 10 times what the paper's grains reach at 5 kPa (about 1e-4): the stress is high "
             "for these contacts and the results may depend on their stiffness; check against a run "
             "with a larger material.kn\n";
      warned = true;
    }
    if (k % scene.check_interval == 0 || k == scene.steps) {
      const Energies e = energies(sim);
      const double mechanical = e.total();
      const double budget = origin->energy_reference + sim.wall_work;
      if (!std::isfinite(mechanical)) {
        blow_up("the energy is not finite (NaN or infinity)");
        break;
      }
      if (mechanical > scene.energy_growth * std::max(budget, 0.0) && mechanical > 0.0) {
        blow_up("the energy grew to " + digits(mechanical) + " J, over " + digits(scene.energy_growth) +
                " times what the start and the walls' work supplied (" + digits(budget) + " J)");
        break;
      }
      last_good = checkpoint_state();
      log << inversions.check(sim);
      if (scene.until.is(StopCondition::Kind::equilibrium) && at_equilibrium(sim, scene.equilibrium, e)) {
        result.outcome = RunOutcome::equilibrium;
        result.message = "at equilibrium (walls within " + digits(100 * scene.equilibrium.stress_tolerance) +
                         "% of their targets, at rest) after " + std::to_string(k) + " steps";
        if (!series_due()) files.row(sim);
        break;
      }
    }
    if (sim.step % scene.check_interval == 0) settle(sim, scene, log);
    const double eps_z = axial_strain(sim.box);
    if (scene.until.is(StopCondition::Kind::axial_strain) && eps_z >= scene.until.axial_strain) {
      result.outcome = RunOutcome::axial_strain;
      result.message = "reached the axial strain " + digits(scene.until.axial_strain) + " after " +
                       std::to_string(k) + " steps";
      files.row(sim);
      break;
    }
    // The row and the snapshot of a step come before its checkpoint: a run killed in between
    // continues from an earlier checkpoint and writes them again (the continuation keeps only
    // what lies at or before its checkpoint).
    if (series_due()) files.row(sim);
    if (snapshot_due(sim.step)) files.snapshot(sim);
    if (scene.checkpoint_interval && k % scene.checkpoint_interval == 0) files.checkpoint(checkpoint_state());
    if (options.stop && options.stop->load()) {
      result.outcome = RunOutcome::interrupted;
      result.message = "interrupted at step " + std::to_string(sim.step) + "; resume with --restart " +
                       files.checkpoint_path().string();
      if (!series_due()) files.row(sim);
      break;
    }
    if (files.failed()) {
      if (!series_due()) files.row(sim);  // the step it stopped at, as an interrupt does
      break;
    }
    if (options.progress && Clock::now() - last_progress > std::chrono::seconds(1)) {
      last_progress = Clock::now();
      const double elapsed = std::chrono::duration<double>(last_progress - started).count();
      // The ETA of a strain-controlled stage follows the strain, not the step cap; both count
      // from where this invocation started.
      const double ran = static_cast<double>(sim.step - first);
      const double done = scene.until.is(StopCondition::Kind::axial_strain)
                              ? std::max(eps_z - eps_z0, 1e-12) / (scene.until.axial_strain - eps_z0)
                              : ran / static_cast<double>(scene.steps - (first - start));
      log << "\r  step " << sim.step << "  eps_z " << std::scientific << std::setprecision(3)
          << eps_z << "  " << std::fixed << std::setprecision(0) << ran / elapsed << " steps/s  ETA "
          << elapsed * (1.0 - done) / done << " s   " << std::defaultfloat << std::flush;
    }
  }
  if (options.progress) log << "\n";
  result.steps = sim.step - start;
  result.seconds = std::chrono::duration<double>(Clock::now() - started).count();
  if (result.outcome == RunOutcome::completed)
    result.message = "completed " + std::to_string(result.steps) + " steps" +
                     (scene.until.is(StopCondition::Kind::equilibrium) ? ", " + rest_report(sim, scene) : "");

  const bool good = result.outcome != RunOutcome::blew_up;
  files.checkpoint(good ? checkpoint_state() : last_good);
  files.grains(good ? sim.grains : last_good.grains);
  if (good) {
    files.snapshot(sim);
  } else if (options.outputs.snapshot) {
    Simulation kept;
    restore_with_pore_water(kept, last_good);
    files.snapshot(kept);
  }
  if (files.failed()) report_output_failure(files, sim.step, result);
  nlohmann::json info = describe(scene, sim, stable);
  info["outcome"] = {{"status", to_string(result.outcome)},
                     {"message", result.message}, {"steps", result.steps}, {"final_step", sim.step},
                     {"time", sim.time}, {"restart", options.restart ? options.restart->string() : ""}};
  {
    const Simulation& state = sim;  // the final (or, after a blow-up, the failing) state
    const Energies e = energies(state);
    const Coordination cn = coordination(state);
    std::vector<double> stresses;
    for (int w = 0; w < Box::kWalls; ++w) stresses.push_back(state.box.stress(w));
    info["final"] = {{"kinetic_energy", e.kinetic}, {"elastic_energy", e.contact + e.wall},
                     {"unbalanced_force_ratio", unbalanced_force_ratio(state)},
                     {"coordination", cn.cn}, {"mechanical_coordination", cn.cn_mech},
                     {"wall_stress", stresses}, {"damping", state.damping},
                     {"box", {state.box.length(0), state.box.length(1), state.box.length(2)}},
                     {"homogeneity", describe(homogeneity(state))}};
    if (!pore.info.is_null()) {
      const PoreMeasures m = pore_measures(state);
      info["final"]["pore_water"] = {{"eps_v_cells", m.eps_v_cells}, {"u_b", m.u_b},
                                     {"inverted_cells", m.inverted_cells}, {"e_pore", m.energy}};
    }
  }
  if (!pore.info.is_null()) info["pore_water"] = pore.info;
  const double ran = static_cast<double>(sim.step - first);  // by this invocation, in result.seconds
  info["timing"] = {{"seconds", result.seconds},
                    {"grain_steps_per_s", result.seconds > 0 ? sim.grains.size() * ran / result.seconds : 0.0}};
  info["version"] = {{"quicksand", QUICKSAND_VERSION}, {"checkpoint_format", kCheckpointVersion}};
  try {
    write_atomically(options.out_dir / "run.json", [&](std::ostream& out) { out << info.dump(2) << '\n'; });
  } catch (const std::exception& e) {
    if (result.outcome != RunOutcome::blew_up) result.outcome = RunOutcome::output_failed;
    result.message += std::string("; run.json could not be written (") + e.what() + ")";
  }
  return result;
}

}  // namespace quicksand
