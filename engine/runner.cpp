#include "engine/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numeric>
#include <ostream>

#include "engine/atomic_file.hpp"
#include "engine/checkpoint.hpp"
#include "engine/measure.hpp"
#include "engine/random.hpp"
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
                                {"target_stress", wall.target_stress}, {"inward_speed", wall.inward_speed}};
  }
  j["walls"]["servo_gain"] = s.box.servo.gain;
  j["walls"]["servo_max_speed"] = s.box.servo.max_speed;
  j["run"] = {{"dt", s.dt}, {"dt_crit", stable.dt_crit}, {"dt_over_dt_crit", s.dt / stable.dt_crit},
              {"stability_study", sc.stability_study}, {"steps", sc.steps},
              {"until", sc.until_equilibrium ? "equilibrium" : "steps"}, {"skin", s.skin},
              {"equilibrium", {{"stress_tolerance", sc.equilibrium.stress_tolerance},
                               {"unbalanced", sc.equilibrium.unbalanced},
                               {"kinetic_ratio", sc.equilibrium.kinetic_ratio}}}};
  j["output"] = {{"interval", sc.output_interval}, {"checkpoint_interval", sc.checkpoint_interval}};
  j["limits"] = {{"overlap_warn", sc.overlap_warn}, {"overlap_stop", sc.overlap_stop},
                 {"energy_growth", sc.energy_growth}, {"check_interval", sc.check_interval}};
  return j;
}

void write_grains_csv(const std::filesystem::path& path, const Grains& g) {
  std::vector<std::size_t> by_id(g.size());
  std::iota(by_id.begin(), by_id.end(), 0);
  std::sort(by_id.begin(), by_id.end(), [&](auto a, auto b) { return g.id[a] < g.id[b]; });
  write_atomically(path, [&](std::ostream& out) {
    out << "id,x,y,z,radius,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz,fixed\n" << std::setprecision(17);
    for (std::size_t i : by_id) {
      out << g.id[i];
      for (const Vec3* v : {&g.position[i]}) out << ',' << v->x << ',' << v->y << ',' << v->z;
      out << ',' << g.radius[i];
      for (const Vec3* v : {&g.velocity[i], &g.angular_velocity[i], &g.force[i], &g.torque[i]})
        out << ',' << v->x << ',' << v->y << ',' << v->z;
      out << ',' << (g.fixed(i) ? 1 : 0) << '\n';
    }
  });
}

bool at_equilibrium(const Simulation& s, const EquilibriumCriteria& c, const Energies& e) {
  for (int w = 0; w < Box::kWalls; ++w) {
    const Wall& wall = s.box.walls[w];
    if (wall.control == WallControl::servo &&
        std::abs(s.box.stress(w) - wall.target_stress) > c.stress_tolerance * wall.target_stress)
      return false;
  }
  const double elastic = e.contact + e.wall;
  return elastic > 0.0 && e.kinetic < c.kinetic_ratio * elastic &&
         unbalanced_force_ratio(s) < c.unbalanced;
}

std::string fixed3(double v) {
  std::ostringstream s;
  s << std::setprecision(3) << v;
  return s.str();
}

}  // namespace

std::string to_string(RunOutcome o) {
  switch (o) {
    case RunOutcome::completed: return "completed";
    case RunOutcome::equilibrium: return "equilibrium";
    case RunOutcome::blew_up: return "blew_up";
    case RunOutcome::interrupted: return "interrupted";
  }
  return "?";
}

RunResult run_scene(const Scene& scene, const RunOptions& options, std::ostream& log) {
  const auto started = Clock::now();
  Simulation sim;
  Rng rng(scene.seed);
  bool refresh = true;
  if (options.restart) {
    const Snapshot snap = read_checkpoint(options.restart->string());
    restore(sim, snap);
    rng.set_state(snap.rng_state);
    // A continuation with the same material keeps the stored forces, so it is bit-identical; a
    // new stage (another material) evaluates them anew.
    const Material& a = snap.material;
    const Material& b = scene.material;
    refresh = !(a.kn == b.kn && a.kt == b.kt && a.mu == b.mu && a.restitution == b.restitution &&
                a.rolling_stiffness == b.rolling_stiffness && a.rolling_friction == b.rolling_friction);
  } else {
    build_state(scene, rng, sim);
  }
  const ServoSettings stored_servo = sim.box.servo;
  const StableStep stable = apply_settings(scene, sim);
  if (options.restart) {
    // The servo's default speed cap follows the box a run starts with: a continuation keeps it.
    if (scene.servo.max_speed == 0.0) sim.box.servo.max_speed = stored_servo.max_speed;
    sim.relist();  // the skin or material may differ from the checkpoint's; springs carry over
    if (refresh) sim.refresh_forces();
  } else {
    sim.prepare();
  }

  std::filesystem::create_directories(options.out_dir);
  const auto dir = options.out_dir;
  const Reference reference = reference_of(sim.box);
  const std::int64_t interval =
      scene.output_interval ? scene.output_interval : std::max<std::int64_t>(1, scene.steps / 100);
  SeriesWriter series(dir / "series.csv", options.restart.has_value());
  if (!options.restart) series.write(sim, reference);

  log << "quicksand: " << sim.grains.size() << " grains, dt = " << sim.dt << " s ("
      << fixed3(sim.dt / stable.dt_crit) << " of the stability limit " << stable.dt_crit
      << " s), " << scene.steps << " steps" << (scene.until_equilibrium ? " at most" : "") << "\n";

  const double energy0 = energies(sim).total();
  const double work0 = sim.wall_work;
  Snapshot last_good = capture(sim, rng.state());
  RunResult result;
  bool warned = false;
  auto last_progress = Clock::now();
  const std::int64_t first = sim.step;
  auto blow_up = [&](const std::string& why) {
    result.outcome = RunOutcome::blew_up;
    result.message = "the run blew up at step " + std::to_string(sim.step) + ": " + why +
                     ". The last good state (step " + std::to_string(last_good.step) +
                     ") is in " + (dir / "checkpoint.h5").string() +
                     "; lower run.dt or run.dt_safety";
  };

  for (std::int64_t k = 1; k <= scene.steps; ++k) {
    const StepReport& rep = sim.advance();
    const double overlap = rep.contacts.max_overlap_ratio;
    if (!(overlap <= scene.overlap_stop)) {
      blow_up("an overlap reached " + fixed3(overlap) + " of the smaller radius (limits.overlap_stop = " +
              fixed3(scene.overlap_stop) + ")");
      break;
    }
    if (overlap > scene.overlap_warn && !warned) {
      log << "quicksand: warning: at step " << sim.step << " an overlap reached " << fixed3(overlap)
          << " of the smaller radius (limits.overlap_warn = " << scene.overlap_warn
          << "); the contacts are stiffer than the paper's (it kept below 1e-4)\n";
      warned = true;
    }
    if (k % scene.check_interval == 0 || k == scene.steps) {
      const Energies e = energies(sim);
      const double mechanical = e.total();
      const double budget = energy0 + (sim.wall_work - work0);
      if (!std::isfinite(mechanical)) {
        blow_up("the energy is not finite (NaN or infinity)");
        break;
      }
      if (mechanical > scene.energy_growth * std::max(budget, 0.0) && mechanical > 0.0) {
        blow_up("the energy grew to " + fixed3(mechanical) + " J, over " + fixed3(scene.energy_growth) +
                " times what the start and the walls' work supplied (" + fixed3(budget) + " J)");
        break;
      }
      last_good = capture(sim, rng.state());
      if (scene.until_equilibrium && at_equilibrium(sim, scene.equilibrium, e)) {
        result.outcome = RunOutcome::equilibrium;
        result.message = "at equilibrium (walls within " + fixed3(100 * scene.equilibrium.stress_tolerance) +
                         "% of their targets, at rest) after " + std::to_string(k) + " steps";
        if ((sim.step - first) % interval != 0) series.write(sim, reference);
        break;
      }
    }
    if (k % interval == 0 || k == scene.steps) series.write(sim, reference);
    if (scene.checkpoint_interval && k % scene.checkpoint_interval == 0)
      write_checkpoint((dir / "checkpoint.h5").string(), capture(sim, rng.state()));
    if (options.stop && options.stop->load()) {
      result.outcome = RunOutcome::interrupted;
      result.message = "interrupted at step " + std::to_string(sim.step) + "; resume with --restart " +
                       (dir / "checkpoint.h5").string();
      series.write(sim, reference);
      break;
    }
    if (options.progress && Clock::now() - last_progress > std::chrono::seconds(1)) {
      last_progress = Clock::now();
      const double elapsed = std::chrono::duration<double>(last_progress - started).count();
      log << "\r  step " << k << "/" << scene.steps << "  " << std::fixed << std::setprecision(0)
          << k / elapsed << " steps/s  ETA " << (scene.steps - k) * elapsed / k << " s   "
          << std::defaultfloat << std::flush;
    }
  }
  if (options.progress) log << "\n";
  result.steps = sim.step - first;
  result.seconds = std::chrono::duration<double>(Clock::now() - started).count();
  if (result.outcome == RunOutcome::completed)
    result.message = "completed " + std::to_string(result.steps) + " steps";

  const bool good = result.outcome != RunOutcome::blew_up;
  write_checkpoint((dir / "checkpoint.h5").string(), good ? capture(sim, rng.state()) : last_good);
  write_grains_csv(dir / "grains.csv", good ? sim.grains : last_good.grains);
  nlohmann::json info = describe(scene, sim, stable);
  info["outcome"] = {{"status", to_string(result.outcome)},
                     {"message", result.message}, {"steps", result.steps}, {"final_step", sim.step},
                     {"time", sim.time}, {"restart", options.restart ? options.restart->string() : ""}};
  {
    const Simulation& state = sim;  // the final (or, after a blow-up, the failing) state
    const Energies e = energies(state);
    std::vector<double> stresses;
    for (int w = 0; w < Box::kWalls; ++w) stresses.push_back(state.box.stress(w));
    info["final"] = {{"kinetic_energy", e.kinetic}, {"elastic_energy", e.contact + e.wall},
                     {"unbalanced_force_ratio", unbalanced_force_ratio(state)},
                     {"coordination", state.grains.size() ? 2.0 * state.last_report().contacts.touching /
                                                                state.grains.size() : 0.0},
                     {"wall_stress", stresses},
                     {"box", {state.box.length(0), state.box.length(1), state.box.length(2)}}};
  }
  info["timing"] = {{"seconds", result.seconds},
                    {"grain_steps_per_s", result.seconds > 0 ? sim.grains.size() * result.steps / result.seconds : 0.0}};
  info["version"] = {{"quicksand", QUICKSAND_VERSION}, {"checkpoint_format", kCheckpointVersion}};
  write_atomically(dir / "run.json", [&](std::ostream& out) { out << info.dump(2) << '\n'; });
  return result;
}

}  // namespace quicksand
