#include "engine/protocol/runner.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <new>
#include <nlohmann/json.hpp>
#include <numeric>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "engine/io/atomic_file.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/protocol/cyclic.hpp"
#include "engine/protocol/equilibrium.hpp"
#include "engine/core/format.hpp"
#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/stability.hpp"
#include "engine/core/random.hpp"
#include "engine/core/team_choice.hpp"
#include "engine/protocol/run_files.hpp"
#include "engine/io/run_record.hpp"
#include "engine/scene/scene_setup.hpp"
#include "engine/io/series.hpp"
#include "engine/parallel/domain.hpp"

namespace quicksand {

void on_every_rank(const Comm* ranks, const std::function<void()>& set_up) {
  std::exception_ptr failure;
  std::string message;
  try {
    set_up();
  } catch (const std::exception& e) {
    failure = std::current_exception();
    message = e.what();
  }
  if (!ranks || !ranks->any(static_cast<bool>(failure))) {
    if (failure) std::rethrow_exception(failure);
    return;
  }
  // Every rank's message (-1 long: it did not fail), the first rank's that failed said by the others.
  const std::vector<char> text = all_gather(*ranks, std::vector<char>(message.begin(), message.end()));
  const std::vector<int> lengths = all_gather(*ranks, std::vector<int>{failure ? static_cast<int>(message.size()) : -1});
  if (failure) std::rethrow_exception(failure);
  std::size_t at = 0;
  int first = 0;
  for (; lengths[first] < 0; ++first) {
  }
  for (int r = 0; r < first; ++r) at += static_cast<std::size_t>(std::max(lengths[r], 0));
  throw DistributedRunError("rank " + std::to_string(first) + " of " + std::to_string(ranks->size()) +
                            " stopped: " + std::string(text.begin() + static_cast<std::ptrdiff_t>(at),
                                                       text.begin() + static_cast<std::ptrdiff_t>(at + lengths[first])));
}

namespace {

using Clock = std::chrono::steady_clock;

// What ends the run, for the log: "until eps_z = 0.01", "until at rest, at most 3000000 steps".
std::string stop_condition(const Scene& scene) {
  const std::string most = scene.steps == Scene::kNoStepLimit ? "" : std::to_string(scene.steps) + " steps";
  switch (scene.until.kind) {
    case StopCondition::Kind::axial_strain:
      return "until eps_z = " + digits(scene.until.axial_strain) + (most.empty() ? "" : ", at most " + most);
    case StopCondition::Kind::equilibrium:
      return "until at rest, at most " + most;
    case StopCondition::Kind::liquefaction:
      return "until liquefied or after " + digits(scene.until.cycles) + " cycles" +
             (most.empty() ? "" : ", at most " + most);
    case StopCondition::Kind::steps:
      break;
  }
  return most;
}

struct PoreWaterSetup {
  nlohmann::json info;          // run.json's "pore_water"; null for a dry run
  bool changed_forces = false;  // the state's forces were computed without (or with other) water
};

// The drained walls' names, in wall order.
std::vector<std::string> drained_wall_names(std::uint8_t bits) {
  std::vector<std::string> names;
  for (int w = 0; w < Box::kWalls; ++w)
    if (bits & (1u << w)) names.emplace_back(Box::name(w));
  return names;
}

// Each drained wall's pressure (Pa) by its name.
nlohmann::json drain_pressures(std::uint8_t bits, const std::array<double, 6>& pressure) {
  nlohmann::json out = nlohmann::json::object();
  for (int w = 0; w < Box::kWalls; ++w)
    if (bits & (1u << w)) out[Box::name(w)] = pressure[static_cast<std::size_t>(w)];
  return out;
}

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
  auto cells = [](bool in_layer) { return std::string(in_layer ? "\"layer\"" : "\"parts\""); };
  if (spec.wall_cells_in_layer != stored.wall_cells_in_layer)
    refuse("wall_cells", cells(stored.wall_cells_in_layer), cells(spec.wall_cells_in_layer));
  // The flow network was built with the mesh, for its conductivity and drained walls.
  same("hydraulic_conductivity", spec.kw > 0.0 ? spec.hydraulic_conductivity : 0.0, stored.hydraulic_conductivity);
  auto walls = [](std::uint8_t bits) { return nlohmann::json(drained_wall_names(bits)).dump(); };
  if (spec.drained_walls != stored.drained_walls) refuse("drained", walls(stored.drained_walls), walls(spec.drained_walls));
  if (spec.drain_pressure != stored.drain_pressure)
    refuse("drained", "pressures " + drain_pressures(stored.drained_walls, stored.drain_pressure).dump() + " Pa",
           drain_pressures(spec.drained_walls, spec.drain_pressure).dump());
}

// run.json's "pore_water" for a mesh just built.
nlohmann::json built_mesh(const pore::MeshReport& r) {
  return {{"source", "built"}, {"slivers", r.n_slivers},
          {"min_relative_volume", r.min_relative_volume},
          {"cells_per_part_mean", r.cells_per_part_mean},
          {"cells_per_part_std", r.cells_per_part_std},
          {"fragments_moved", r.fragments_moved}, {"tiny_parts_merged", r.tiny_parts_merged},
          {"wall_cells_left_out", r.wall_cells_left_out}, {"cut_off_cells_left_out", r.cut_off_cells_left_out},
          {"wall_cells_joined", r.wall_cells_joined},
          {"triangulation_seconds", r.triangulation_seconds},
          {"partition_seconds", r.partition_seconds},
          {"seconds", r.triangulation_seconds + r.partition_seconds}};
}

// Completes run.json's "pore_water" (`info`: where the mesh came from) with the settings and the
// mesh the state holds, and logs them.
nlohmann::json describe_pore_water(const Scene& scene, const Simulation& sim, nlohmann::json info,
                                   std::ostream& log) {
  const PoreWaterSpec& spec = *scene.pore_water;
  const PoreWaterTerm& water = *find_pore_water(sim);
  info.update({{"kw", spec.kw}, {"cells_per_part", spec.cells_per_part}, {"seed", spec.seed},
               {"build", "start"}, {"boundary_layer", spec.boundary_layer},
               {"wall_cells", water.wall_cells_in_layer() ? "layer" : "parts"},
               {"layer_reference_volume", water.constraint().layer_reference_volume()},
               {"hydraulic_conductivity", water.hydraulic_conductivity()},
               {"drained", drained_wall_names(water.drained_walls())},
               {"drain_pressure", drain_pressures(water.drained_walls(), water.drain_pressure())},
               {"cells", water.constraint().n_cells()},
               {"parts", water.constraint().n_parts()},
               {"stiffness_over_mass", water.max_stiffness_over_mass(sim.grains)},
               {"remesh_inverted", spec.remesh_inverted ? nlohmann::json(*spec.remesh_inverted) : nlohmann::json()}});
  log << "quicksand: pore water: Kw = " << spec.kw << " Pa, " << water.constraint().n_cells()
      << " cells in " << water.constraint().n_parts() << " parts"
      << (info["source"] == "checkpoint" ? ", continued from the checkpoint" : "") << "\n";
  return info;
}

// The scene's pore water on a restored state: the checkpoint's mesh when it has one (never
// rebuilt on restart), else one built from the current centres.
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
  nlohmann::json info;
  if (stored) {
    check_continuation(scene, *stored);
    sim.force_terms.push_back(std::make_unique<PoreWaterTerm>(std::move(*stored), sim.grains, sim.box));
    info["source"] = "checkpoint";
  } else {
    pore::MeshReport r;
    sim.force_terms.push_back(build_pore_water(scene, sim.grains, sim.box, &r));
    log << "quicksand: pore water mesh: " << summary(r) << "\n";
    info = built_mesh(r);
    out.changed_forces = true;
  }
  out.info = describe_pore_water(scene, sim, std::move(info), log);
  return out;
}

// Whether the stage stopped on a state that cannot go on (a blow-up, an error inside a step): its
// files then hold the last good state, and that stays the outcome when a write fails too.
bool fell_back(RunOutcome o) { return o == RunOutcome::blew_up || o == RunOutcome::error; }

// "resume with --restart DIR/checkpoint.h5 (its state of step N)", or `otherwise` when the run
// has written none.
std::string resume_text(const RunFiles& files, const std::string& otherwise) {
  const auto checkpoint = files.checkpoint_step();
  return checkpoint ? "resume with --restart " + files.checkpoint_path().string() + " (its state of step " +
                          std::to_string(*checkpoint) + ")"
                    : otherwise;
}

// A write that failed stops the run: the message says which and where to resume from.
void report_output_failure(const RunFiles& files, std::int64_t step, RunResult& result) {
  if (fell_back(result.outcome)) {
    result.message += "; " + files.failure();
    return;
  }
  result.outcome = RunOutcome::output_failed;
  result.message = files.failure() + "; the run stopped at step " + std::to_string(step) + ": " +
                   resume_text(files, "no checkpoint could be written");
}

// The address space a run keeps for its outputs (RunFiles' room): measured (an address-space limit
// cut to the run's size after its first checkpoint) at 8-16 MB for the snapshot and checkpoint of
// 14000 dry grains, 32-40 MB with the pore water's 85909 cells; twice that, from the whole sample.
std::size_t output_room(const Simulation& s) {
  const PoreWaterTerm* water = find_pore_water(s);
  return (std::size_t{8} << 20) + 2048 * s.grains.size() + (water ? 512 * water->constraint().n_cells() : 0);
}

// The room kept for the outputs could not be taken back after them (on some rank): they were all
// written, the next might not be, so the run stops there, its state whole.
class MemoryShort : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string error_text(const std::exception& e) {
  return dynamic_cast<const std::bad_alloc*>(&e) ? std::string("out of memory (") + e.what() + ")" : e.what();
}

}  // namespace

std::string to_string(RunOutcome o) {
  switch (o) {
    case RunOutcome::completed: return "completed";
    case RunOutcome::equilibrium: return "equilibrium";
    case RunOutcome::blew_up: return "blew_up";
    case RunOutcome::interrupted: return "interrupted";
    case RunOutcome::stopped: return "stopped";
    case RunOutcome::axial_strain: return "axial_strain";
    case RunOutcome::liquefied: return "liquefied";
    case RunOutcome::cycles: return "cycles";
    case RunOutcome::not_at_rest: return "not_at_rest";
    case RunOutcome::output_failed: return "output_failed";
    case RunOutcome::error: return "error";
  }
  return "?";
}

bool continues_run(const std::filesystem::path& checkpoint, const std::filesystem::path& run_dir) {
  namespace fs = std::filesystem;
  return fs::exists(checkpoint) && fs::exists(run_dir) &&
         fs::equivalent(fs::absolute(checkpoint).parent_path(), fs::absolute(run_dir));
}

namespace {

// One stage of a run: set up (fresh or from a checkpoint), stepped to its stop condition under
// the blow-up guard, its outputs written through RunFiles, and run.json at the end.
class StageRun {
 public:
  StageRun(const Scene& scene, const RunOptions& options, std::ostream& log);
  RunResult run();

 private:
  void check_run_directory() const;
  void distribute();
  void start_cycles();
  void set_up_fresh();
  void restore_checkpoint();
  void open_outputs();
  // One step and what follows it; false once the run stops.
  bool step();
  StepReport advance();
  // The whole sample's state: in a distributed run gathered from the ranks into sim_ when a step
  // has moved it on (a collective: every rank asks at the same steps, as their logic is the same).
  Simulation& whole();
  // The simulation the ranks step: a distributed run's share, or the whole one.
  Simulation& stepped() { return domain_ ? domain_->local() : sim_; }
  // The series row of the state now, measured over the ranks' shares (a collective).
  SeriesRow row_now() { return measure_row(stepped()); }
  // The state the blow-up guard falls back to: of the whole sample, or of this rank's share
  // (good_owned_: its own grains), gathered only when it is written.
  void keep_good_state() {
    last_good_ = state_of(stepped());
    if (domain_) good_owned_ = domain_->owned();
  }
  bool output_failed();  // on any rank (the first writes all but snapshot pieces and checkpoint shares)
  bool writes() const { return !ranks_ || ranks_->rank() == 0; }
  // The snapshot's share this rank writes: its own grains (the cuts of the last relist).
  SnapshotPiece piece() const {
    if (!domain_) return {};
    const std::vector<std::size_t>& starts = domain_->starts();
    return {ranks_, {starts[ranks_->rank()], starts[ranks_->rank() + 1]}};
  }
  bool overlaps_allowed(const StepReport& rep);
  // Whether the stage stops at its step k: a blow-up, at rest, or the axial strain reached.
  bool stops_at(std::int64_t k);
  bool ended_at_checkpoint();
  bool check(std::int64_t k);  // the energy guard, the last good state, the rest condition
  bool remesh_if_degraded();   // pore_water.remesh_inverted
  void count_remesh(const pore::MeshReport& report, double seconds);
  bool reached_strain(std::int64_t k, double eps_z);
  bool cycles_ended();  // a cyclic stage's end, at a check
  void write_due_outputs(std::int64_t k);
  void write_checkpoint_now();
  void stop_resumably(RunOutcome outcome, const std::string& what);
  bool stop_requested();
  bool callback_stops(std::int64_t k);
  void report_progress(double eps_z);
  void finish();
  void write_run_json();

  std::int64_t start() const { return origin_.start_step; }
  bool series_due() const {
    const std::int64_t n = sim_.step - start();
    return n % interval_ == 0 || n == scene_.steps;
  }
  // Snapshots fall on multiples of the absolute step.
  bool snapshot_due(std::int64_t step) const {
    return scene_.snapshot_interval && (step == start() || step % scene_.snapshot_interval == 0);
  }
  SavedState checkpoint_state() const { return state_of(sim_); }
  SavedState state_of(const Simulation& s) const {
    SavedState saved = capture(s, rng_.state());
    saved.stage = origin_;
    if (cycles_) saved.cycle = cycles_->progress();
    return saved;
  }
  // `remedy` ends the message: what to change (by default, the step).
  void blow_up(const std::string& why, const std::string& remedy = "lower run.dt or run.dt_safety");
  void fail_inside_step(const std::exception& e);
  void short_of_memory(const MemoryShort& e);
  // Runs the outputs `write` with the room kept for them, and takes it back after: MemoryShort on
  // every rank when some rank cannot (one collective).
  template <class Write>
  void with_room(Write write) {
    files_->release_room();
    write();
    const bool short_here = !files_->take_room_back();
    if (ranks_ ? ranks_->any(short_here) : short_here)
      throw MemoryShort("out of memory: " + files_->room_text() + " were not free again after its outputs" +
                        (ranks_ && !short_here ? " on another rank" : "") +
                        " (its address space is limited: ulimit -v)");
  }

  const Scene& scene_;
  const RunOptions& options_;
  const Comm* const ranks_;  // a distributed run's (more than one rank), or null
  std::ostream& log_;
  // A run that continues its own directory's checkpoint is the same stage going on: it keeps the
  // stage's reference box and appends to its series. From any other checkpoint a new stage starts.
  const bool continuation_;
  const Clock::time_point started_ = Clock::now();
  Simulation sim_;
  std::optional<Domain> domain_;  // this rank's share of a distributed run
  bool synced_ = true;            // sim_ holds the domain's state (whole())
  TeamChoice team_;  // the steps on the team of threads or on one, as timed
  Rng rng_;
  StableStep stable_;
  PoreWaterSetup pore_;
  std::optional<StageOrigin> stored_origin_;  // a continuation's, from its checkpoint
  CycleProgress stored_cycle_;                // a continuation's, from its checkpoint
  std::optional<CycleWatch> cycles_;          // a cyclic stage's end
  StageOrigin origin_;
  std::int64_t interval_ = 1;  // series rows, counted from the stage's start
  std::optional<RunFiles> files_;
  std::optional<InversionWatch> inversions_;  // the first inverted pore cell, reported once (no remeshing)
  SavedState last_good_;
  bool ends_with_good_ = false;  // a blow-up or an error inside a step: the files end with last_good_
  GrainRange good_owned_;  // a distributed run's: the own grains of last_good_.grains
  RunResult result_;
  bool warned_ = false;
  bool remesh_failed_ = false;  // a remesh gave no mesh: no more tries this invocation
  std::int64_t warned_at_ = 0;  // the step of the overlap warning
  std::int64_t first_ = 0;  // this invocation's first step, for its speed and ETA
  double eps_z0_ = 0.0;
  Clock::time_point last_progress_ = Clock::now();
};

StageRun::StageRun(const Scene& scene, const RunOptions& options, std::ostream& log)
    : scene_(scene),
      options_(options),
      ranks_(options.ranks && options.ranks->size() > 1 ? options.ranks : nullptr),
      log_(log),
      continuation_(options.restart && continues_run(*options.restart, options.out_dir)),
      rng_(scene.seed) {
  check_run_directory();
  if (options.restart) restore_checkpoint();
  else set_up_fresh();
  origin_ = stored_origin_ ? *stored_origin_ : StageOrigin{sim_.step, energies(sim_).total() - sim_.wall_work};
  start_cycles();
  interval_ = scene.output_interval ? scene.output_interval : std::max<std::int64_t>(1, scene.steps / 100);
  distribute();
  on_every_rank(ranks_, [&] { open_outputs(); });
  // Outside the set-up every rank must pass: with ranks the snapshots are a collective.
  if (continuation_) with_room([&] { files_->resume_snapshots(sim_, sim_.time, snapshot_due(sim_.step), piece()); });
  // With remeshing on, an inverted cell is what triggers the next mesh, not a warning.
  if (!scene_.pore_water || !scene_.pore_water->remesh_inverted) inversions_.emplace(sim_);
  keep_good_state();
  first_ = sim_.step;
  eps_z0_ = axial_strain(sim_.box);
}

void StageRun::check_run_directory() const {
  if (!options_.overwrite && std::filesystem::exists(options_.out_dir / "run.json") && !continuation_)
    throw RunDirectoryError(options_.out_dir.string() + " holds a run already (run.json): expected "
                            "a new directory, its own checkpoint to continue (--restart " +
                            (options_.out_dir / "checkpoint.h5").string() + "), or --overwrite");
}

// Each rank takes its share of the set-up state, which every rank built alike.
void StageRun::distribute() {
  if (!ranks_) return;
  const std::string on = "a run on " + std::to_string(ranks_->size()) + " ranks: ";
  if (options_.outputs.callback)
    throw DistributedRunError(on + "a stage's callback (Catalyst, the Python module) runs on one rank only so far");
  try {
    domain_.emplace(sim_, *ranks_);
  } catch (const std::invalid_argument& e) {
    throw DistributedRunError(on + e.what() + "; run it without mpirun");
  }
}

StepReport StageRun::advance() {
  if (!domain_) return team_.advance(sim_);
  const StepReport report = team_.advance(domain_->local());
  const Simulation& local = domain_->local();
  sim_.box = local.box;  // the walls are the same on every rank
  sim_.step = local.step;
  sim_.time = local.time;
  sim_.wall_work = local.wall_work;
  synced_ = false;
  return report;
}

Simulation& StageRun::whole() {
  if (domain_ && !synced_) {
    sim_.grains = domain_->gather_grains();
    relist_with_springs(sim_, domain_->gather_springs());
    if (PoreWaterTerm* water = find_pore_water(sim_)) water->follow(*domain_->pore_water(), sim_.grains, sim_.box);
    synced_ = true;
  }
  return sim_;
}

bool StageRun::output_failed() { return ranks_ ? ranks_->any(files_->failed()) : files_->failed(); }

// The cycle's phase counts from the stage's first step; its first move is set here, the rest
// by each step (Simulation::advance), so a continuation moves the walls as the uninterrupted run.
void StageRun::start_cycles() {
  if (!scene_.cycle) return;
  sim_.box.cycle = scene_.cycle;
  sim_.box.cycle->start_step = start();
  sim_.box.follow_cycle(sim_.step, sim_.dt);
  cycles_.emplace(scene_.until, stored_cycle_);
}

void StageRun::set_up_fresh() {
  pore::MeshReport mesh;
  stable_ = set_up(scene_, rng_, sim_, &mesh);
  if (scene_.pore_water) {
    log_ << "quicksand: pore water mesh: " << summary(mesh) << "\n";
    pore_.info = describe_pore_water(scene_, sim_, built_mesh(mesh), log_);
  }
}

void StageRun::restore_checkpoint() {
  SavedState saved = read_checkpoint(options_.restart->string());
  restore(sim_, saved);
  if (continuation_) {
    stored_origin_ = saved.stage;
    stored_cycle_ = saved.cycle;
  } else {
    sim_.box.set_reference();
  }
  rng_.set_state(saved.rng_state);
  // The damping stays on where it was (with the scene's rate; see settle()).
  sim_.damping = saved.damping > 0.0 ? scene_.damping : 0.0;
  // A continuation with the same material and damping keeps the stored forces, so it is
  // bit-identical; a new stage (another material) evaluates them anew. (The wall dashpot reads
  // the grains' motion relative to an affine stretch: a change of method changes the forces too.)
  const Material& a = saved.material;
  const Material& b = scene_.material;
  const bool refresh = !(a.kn == b.kn && a.kt == b.kt && a.mu == b.mu && a.restitution == b.restitution &&
                         a.rolling_stiffness == b.rolling_stiffness &&
                         a.rolling_friction == b.rolling_friction && saved.damping == sim_.damping &&
                         scene_.affine == saved.box.affine);
  const ServoSettings stored_servo = sim_.box.servo;
  apply_settings(scene_, sim_);
  sim_.relist();  // the skin or material may differ from the checkpoint's; springs carry over
  // Pore water before the time step, whose stability limit includes the pore stiffness.
  pore_ = attach_pore_water(scene_, std::move(saved.pore_water), sim_, log_);
  if (refresh || pore_.changed_forces) sim_.refresh_forces();
  stable_ = apply_time_step(scene_, sim_);
  // The servo's default speed cap follows the box a run starts with: a continuation keeps it.
  if (scene_.servo.max_speed == 0.0) sim_.box.servo.max_speed = stored_servo.max_speed;
}

// A continuation cuts its outputs back to the checkpoint (a killed run wrote past it): its series
// here, its snapshots after (resume_snapshots).
void StageRun::open_outputs() {
  files_.emplace(options_.out_dir, options_.outputs,
                 continuation_ ? std::optional(SeriesResume{sim_.step, series_due()}) : std::nullopt,
                 output_room(sim_), writes(), ranks_ ? options_.collective_files : nullptr);
  if (!continuation_ && writes()) files_->row(measure_row(sim_));  // the whole sample: no collective
}

RunResult StageRun::run() {
  log_ << "quicksand: " << sim_.grains.size() << " grains, dt = " << sim_.dt << " s ("
       << digits(sim_.dt / stable_.dt_crit) << " of the stability limit " << stable_.dt_crit
       << " s), " << stop_condition(scene_) << "\n";
  try {
    if (!continuation_ && scene_.snapshot_interval) with_room([&] { files_->snapshot(sim_, piece()); });
    // step() stops the loop once a write has failed; before the first, the opening writes may have.
    if (!ended_at_checkpoint() && !output_failed()) {
      while (sim_.step - start() < scene_.steps && step()) {
      }
    }
  } catch (const MemoryShort& e) {
    short_of_memory(e);
  } catch (const std::exception& e) {
    fail_inside_step(e);
  }
  if (options_.progress) log_ << "\n";
  finish();
  write_run_json();
  if (ranks_) {
    // No rank reads the stage's files (a triaxial run's next stage starts from its checkpoint)
    // before the first has written them, and a write that failed there ends the run on every rank.
    if (ranks_->any(result_.outcome == RunOutcome::output_failed)) result_.outcome = RunOutcome::output_failed;
  }
  return result_;
}

bool StageRun::step() {
  const StepReport rep = advance();
  const std::int64_t k = sim_.step - start();  // the stage's step count
  if (!overlaps_allowed(rep)) return false;
  if (stops_at(k)) {
    if (result_.outcome != RunOutcome::blew_up) files_->row(row_now());  // the state it stopped at
    return false;
  }
  if (sim_.step % scene_.check_interval == 0) {
    settle(stepped(), scene_, log_);
    sim_.damping = stepped().damping;
  }
  write_due_outputs(k);
  if (stop_requested() || callback_stops(k)) return false;
  if (output_failed()) {
    if (!series_due()) files_->row(row_now());  // the step it stopped at, as an interrupt does
    return false;
  }
  report_progress(axial_strain(sim_.box));
  return true;
}

bool StageRun::stops_at(std::int64_t k) {
  if ((k % scene_.check_interval == 0 || k == scene_.steps) && (!check(k) || cycles_ended())) return true;
  return reached_strain(k, axial_strain(sim_.box));
}

// A run killed after its stage stopped (the final checkpoint written) but before run.json
// continues from that final state: the stage is over there, without another step. Its row was
// kept by the series cut when due, so only an off-interval one is written again.
bool StageRun::ended_at_checkpoint() {
  const std::int64_t k = sim_.step - start();
  if (!continuation_ || k == 0 || !stops_at(k)) return false;
  if (result_.outcome != RunOutcome::blew_up && !series_due() && writes()) files_->row(measure_row(sim_));
  return true;
}

void StageRun::blow_up(const std::string& why, const std::string& remedy) {
  result_.outcome = RunOutcome::blew_up;
  ends_with_good_ = true;
  result_.message = "the run blew up at step " + std::to_string(sim_.step) + ": " + why +
                    ". The last good state (step " + std::to_string(last_good_.step) + ") is in " +
                    files_->checkpoint_path().string() + "; " + remedy;
}

// One process keeps the last good state, as after a blow-up; a rank cannot (the others wait for it
// in a collective), so it names the last checkpoint and the job ends.
void StageRun::fail_inside_step(const std::exception& e) {
  const std::string what = "error after step " + std::to_string(sim_.step) +
                           (ranks_ ? " on rank " + std::to_string(ranks_->rank()) + " of " +
                                         std::to_string(ranks_->size())
                                   : "") +
                           ": " + error_text(e);
  if (ranks_)
    throw RankFailure(what + "; the job stops on every rank: " +
                      resume_text(*files_, "no checkpoint was written yet"));
  files_->release_room();  // the run ends: its last outputs, and the restore below, may use it
  result_.outcome = RunOutcome::error;
  ends_with_good_ = true;
  result_.message = what + ". The last good state (step " + std::to_string(last_good_.step) + ") is in " +
                    files_->checkpoint_path().string() + "; resume with --restart from it";
  // The state the error left may be half stepped (a list resized, its pairs not): it goes, with its
  // memory, and the last good state takes its place for run.json and the files finish() writes.
  sim_ = Simulation{};
  restore_with_pore_water(sim_, last_good_);
}

// Every rank stops here (they agreed), its state whole and the step's outputs written; the state
// it stopped at is the one to end with.
void StageRun::short_of_memory(const MemoryShort& e) {
  try {
    stop_resumably(RunOutcome::error, std::string(e.what()) + "; the run stopped");
  } catch (const std::bad_alloc& again) {  // the off-interval row: the outcome stands without it
    // A rank cannot stop alone inside the row's collectives: the job ends.
    if (ranks_) throw RankFailure(result_.message + "; then on rank " + std::to_string(ranks_->rank()) + ": " + error_text(again));
  }
}

bool StageRun::overlaps_allowed(const StepReport& rep) {
  const double overlap = rep.contacts.max_overlap_ratio;
  if (!(overlap <= scene_.overlap_stop)) {
    const std::string why = "an overlap reached " + digits(overlap) +
                            " of the smaller radius (limits.overlap_stop = " + digits(scene_.overlap_stop) + ")";
    // An unstable step overshoots within a few steps; overlaps that grew over many steps since the
    // warning are a stress the linear contacts were not meant for.
    if (warned_ && sim_.step - warned_at_ >= scene_.check_interval)
      blow_up(why + ", " + std::to_string(sim_.step - warned_at_) + " steps after the overlap warning",
              "the stress grew past the small overlaps the contact law is meant for, not through an "
              "unstable step (a sample locked by its water or its volume, as at Nc = 1 or at "
              "constant volume, or squeezed far beyond its walls' targets); a larger material.kn "
              "keeps the overlaps small");
    else
      blow_up(why);
    return false;
  }
  if (overlap > scene_.overlap_warn && !warned_) {
    log_ << "quicksand: warning: at step " << sim_.step << " an overlap reached " << digits(overlap)
         << " of the smaller radius (limits.overlap_warn = " << scene_.overlap_warn
         << "), 10 times what the paper's grains reach at 5 kPa (about 1e-4): the stress is high "
            "for these contacts and the results may depend on their stiffness; check against a run "
            "with a larger material.kn\n";
    warned_ = true;
    warned_at_ = sim_.step;
  }
  return true;
}

// The checks read the ranks' shares (energies, rest: sums over every rank's own grains, the same
// bits) rather than gathering the whole sample, and keep each rank's share of the good state.
bool StageRun::check(std::int64_t k) {
  const Energies e = energies(stepped());
  const double mechanical = e.total();
  const double budget = origin_.energy_reference + sim_.wall_work;
  if (!std::isfinite(mechanical)) {
    blow_up("the energy is not finite (NaN or infinity)");
    return false;
  }
  if (mechanical > scene_.energy_growth * std::max(budget, 0.0) && mechanical > 0.0) {
    blow_up("the energy grew to " + digits(mechanical) + " J, over " + digits(scene_.energy_growth) +
            " times what the start and the walls' work supplied (" + digits(budget) + " J)");
    return false;
  }
  if (!remesh_if_degraded()) return false;
  keep_good_state();
  if (inversions_) log_ << inversions_->check(stepped());
  if (scene_.until.is(StopCondition::Kind::equilibrium) && at_equilibrium(stepped(), scene_.equilibrium, e)) {
    result_.outcome = RunOutcome::equilibrium;
    result_.message = "at equilibrium (walls within " + digits(100 * scene_.equilibrium.stress_tolerance) +
                      "% of their targets, at rest) after " + std::to_string(k) + " steps";
    return false;
  }
  return true;
}

// Before the check's good state is kept, so that a checkpoint written at this step holds the new
// mesh and a continuation from it goes on as the uninterrupted run. The stored forces stay: the
// next step evaluates the new mesh's. dt stays as the stage chose it (a cyclic stage's phase counts
// steps of one dt) unless it exceeds the new mesh's stability limit: then the run stops, resumable,
// and the restart picks dt from the new mesh. Returns false when it stops.
bool StageRun::remesh_if_degraded() {
  // After a remesh that gave no mesh the mesh stays degraded: trying again at every check would
  // triangulate every check_interval steps for nothing.
  const PoreWaterTerm* share = find_pore_water(stepped());
  if (!share || remesh_failed_ || !scene_.pore_water->remesh_inverted ||
      !share->degraded(*scene_.pore_water->remesh_inverted, ranks_))
    return true;
  // On ranks every rank remeshes the whole sample alike (the same centres give the same mesh) and
  // takes its share of the new term.
  whole();
  const PoreWaterTerm* water = find_pore_water(sim_);
  const auto started = Clock::now();
  pore::MeshReport report;
  std::unique_ptr<PoreWaterTerm> fresh;
  try {
    fresh = water->remeshed(sim_.grains, sim_.box, sim_.step, &report);
  } catch (const std::invalid_argument& e) {  // no mesh from these centres: keep the old one
    log_ << "quicksand: warning: at step " << sim_.step << " the pore mesh could not be rebuilt (" << e.what()
         << "); the run goes on with the mesh it has, without remeshing\n";
    remesh_failed_ = true;
    return true;
  }
  PoreWaterTerm& term = *fresh;
  for (auto& t : sim_.force_terms)
    if (t.get() == water) t = std::move(fresh);
  count_remesh(report, std::chrono::duration<double>(Clock::now() - started).count());
  const double omega2 =
      sim_.force_terms_omega2() - term.max_stiffness_over_mass(sim_.grains) + term.mesh_stiffness_over_mass();
  const double limit = stable_step(sim_.grains, sim_.material, omega2).dt_crit;
  const bool stiffer = !(sim_.dt <= limit || scene_.stability_study);
  if (stiffer) term.adopt_mesh_stiffness();
  if (domain_) domain_->replace_pore_water(term);
  if (!stiffer) return true;
  stop_resumably(RunOutcome::stopped, "the pore mesh rebuilt at step " + std::to_string(sim_.step) +
                                          " is stiffer: its stability limit dt_crit = " + digits(limit, 6) +
                                          " s is below the run's dt = " + digits(sim_.dt, 6) +
                                          " s, so the run stopped (the restart chooses dt from the new mesh)");
  return false;
}

// run.json's pore_water.remesh, and one log line for the first.
void StageRun::count_remesh(const pore::MeshReport& report, double seconds) {
  nlohmann::json& info = pore_.info["remesh"];
  if (info.is_null()) info = {{"count", 0}, {"seconds", 0.0}, {"mesh_seconds", 0.0}};
  info["count"] = info["count"].get<int>() + 1;
  info["seconds"] = info["seconds"].get<double>() + seconds;
  info["mesh_seconds"] = info["mesh_seconds"].get<double>() + report.triangulation_seconds + report.partition_seconds;
  info["last_step"] = sim_.step;
  if (info["count"] == 1)
    log_ << "quicksand: at step " << sim_.step << " (eps_z = " << digits(axial_strain(sim_.box))
         << ") the pore mesh was rebuilt for the first time (" << report.n_cells << " cells, " << digits(seconds)
         << " s); run.json counts the rebuilds\n";
}

bool StageRun::cycles_ended() {
  if (!cycles_) return false;
  const std::optional<CycleEnd> end = cycles_->check(stepped());  // p': a sum over the ranks' shares
  if (!end) return false;
  result_.outcome = end->liquefied ? RunOutcome::liquefied : RunOutcome::cycles;
  result_.message = end->message;
  return true;
}

bool StageRun::reached_strain(std::int64_t k, double eps_z) {
  if (!scene_.until.is(StopCondition::Kind::axial_strain) || eps_z < scene_.until.axial_strain) return false;
  result_.outcome = RunOutcome::axial_strain;
  result_.message = "reached the axial strain " + digits(scene_.until.axial_strain) + " after " +
                    std::to_string(k) + " steps";
  return true;
}

// The row and the snapshot of a step come before its checkpoint: a run killed in between
// continues from an earlier checkpoint and writes them again (the continuation keeps only what
// lies at or before its checkpoint).
void StageRun::write_due_outputs(std::int64_t k) {
  const bool checkpoint = scene_.checkpoint_interval && k % scene_.checkpoint_interval == 0;
  if (!series_due() && !snapshot_due(sim_.step) && !checkpoint) return;
  const auto write = [&] {
    if (series_due()) files_->row(row_now());
    if (snapshot_due(sim_.step)) files_->snapshot(whole(), piece());
    if (checkpoint) write_checkpoint_now();
  };
  if (k == scene_.steps) {  // the stage's last: finish() keeps the room for its outputs
    files_->release_room();
    write();
  } else {
    with_room(write);
  }
}

// Where the ranks write it together, each its own part of the state: no rank gathers the whole
// sample for it.
void StageRun::write_checkpoint_now() {
  if (domain_ && files_->writes_checkpoint_parts()) {
    files_->checkpoint_part(Domain::own_part(state_of(stepped()), domain_->owned()));
    return;
  }
  whole();
  files_->checkpoint(checkpoint_state());
}

// The stage stops after this step with the row of the step it stopped at; finish() writes the
// checkpoint to resume from.
void StageRun::stop_resumably(RunOutcome outcome, const std::string& what) {
  result_.outcome = outcome;
  result_.message = what + " at step " + std::to_string(sim_.step) + "; resume with --restart " +
                    files_->checkpoint_path().string();
  if (!series_due()) files_->row(row_now());
}

// Every rank stops at the same step (a signal may reach only some).
bool StageRun::stop_requested() {
  bool stop = options_.stop && options_.stop->load();
  if (ranks_) stop = ranks_->any(stop);
  if (!stop) return false;
  stop_resumably(RunOutcome::interrupted, "interrupted");
  return true;
}

bool StageRun::callback_stops(std::int64_t k) {
  const StageOutputs& out = options_.outputs;
  if (!out.callback || out.callback_interval <= 0 || k % out.callback_interval != 0) return false;
  bool goes_on = true;
  with_room([&] { goes_on = out.callback(sim_); });  // Catalyst builds VTK data
  if (goes_on) return false;
  stop_resumably(RunOutcome::stopped, "stopped by the callback");
  return true;
}

// The ETA of a strain-controlled stage follows the strain, not the step cap; both count from
// where this invocation started.
void StageRun::report_progress(double eps_z) {
  if (!options_.progress || Clock::now() - last_progress_ <= std::chrono::seconds(1)) return;
  last_progress_ = Clock::now();
  const double elapsed = std::chrono::duration<double>(last_progress_ - started_).count();
  const double ran = static_cast<double>(sim_.step - first_);
  const double done = scene_.until.is(StopCondition::Kind::axial_strain)
                          ? std::max(eps_z - eps_z0_, 1e-12) / (scene_.until.axial_strain - eps_z0_)
                          : ran / static_cast<double>(scene_.steps - (first_ - start()));
  log_ << "\r  step " << sim_.step << "  eps_z " << std::scientific << std::setprecision(3) << eps_z
       << "  " << std::fixed << std::setprecision(0) << ran / elapsed << " steps/s  ETA "
       << elapsed * (1.0 - done) / done << " s   " << std::defaultfloat << std::flush;
}

// The final checkpoint, grains.csv and snapshot: of the state it stopped at, or after a blow-up or
// an error of the last good state (restored with its own pore water to be looked at).
void StageRun::finish() {
  files_->release_room();
  whole();
  result_.steps = sim_.step - start();
  result_.seconds = std::chrono::duration<double>(Clock::now() - started_).count();
  if (result_.outcome == RunOutcome::completed)
    result_.message = "completed " + std::to_string(result_.steps) + " steps" +
                      (scene_.until.is(StopCondition::Kind::equilibrium) ? ", " + rest_report(sim_, scene_) : "");
  if (!ends_with_good_) {
    files_->checkpoint(checkpoint_state());
    files_->grains(sim_.grains);
    files_->snapshot(sim_, piece());
  } else {
    const SavedState last = domain_ ? domain_->gather_saved(last_good_, good_owned_) : last_good_;
    files_->checkpoint(last);
    files_->grains(last.grains);
    if (options_.outputs.snapshot) {
      Simulation kept;
      restore_with_pore_water(kept, last);
      files_->snapshot(kept, piece());
    }
  }
  if (files_->failed()) report_output_failure(*files_, sim_.step, result_);
}

// run.json: the final measures are those of the state it stopped at (after a blow-up, the
// failing one; after an error, the last good one, which replaced it).
void StageRun::write_run_json() {
  if (!writes()) return;
  nlohmann::json info = describe_run(scene_, sim_, stable_);
  info["outcome"] = {{"status", to_string(result_.outcome)}, {"message", result_.message},
                     {"steps", result_.steps}, {"final_step", sim_.step}, {"time", sim_.time},
                     {"restart", options_.restart ? options_.restart->string() : ""}};
  info["output"]["room_bytes"] = files_->room_bytes();  // the address space kept for writing the files
  info["final"] = final_measures(sim_);
  if (cycles_) info["cyclic"] = cycles_->describe(sim_);
  if (!pore_.info.is_null()) info["pore_water"] = pore_.info;
  const double ran = static_cast<double>(sim_.step - first_);  // by this invocation, in result.seconds
  info["timing"] = {{"seconds", result_.seconds},
                    {"grain_steps_per_s", result_.seconds > 0 ? sim_.grains.size() * ran / result_.seconds : 0.0},
                    {"threads", omp_get_max_threads()},  // per rank
                    {"ranks", ranks_ ? ranks_->size() : 1},
                    {"rebalances", domain_ ? domain_->rebalances() : 0},  // the ownership cuts moved
                    {"team_steps", team_.team_steps()},
                    {"kernel", name(sim_.contacts().kernel_level())}};
  info["version"] = {{"quicksand", QUICKSAND_VERSION}, {"checkpoint_format", kCheckpointVersion}};
  try {
    write_atomically(options_.out_dir / "run.json", [&](std::ostream& out) { out << info.dump(2) << '\n'; });
  } catch (const std::exception& e) {
    if (!fell_back(result_.outcome)) result_.outcome = RunOutcome::output_failed;
    result_.message += std::string("; run.json could not be written (") + e.what() + ")";
  }
}

}  // namespace

RunResult run_scene(const Scene& scene, const RunOptions& options, std::ostream& log) {
  return StageRun(scene, options, log).run();
}

}  // namespace quicksand
