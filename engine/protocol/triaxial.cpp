#include "engine/protocol/triaxial.hpp"

#include <algorithm>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "engine/io/atomic_file.hpp"
#include "engine/core/format.hpp"
#include "engine/io/run_record.hpp"
#include "engine/scene/resources.hpp"

namespace quicksand {
namespace fs = std::filesystem;
namespace {

// Series rows of the shear every this many steps unless [output] says: the loose sample's peak
// comes within the first 1e-4 of strain, a few hundred steps.
constexpr std::int64_t kShearInterval = 200;

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw RunDirectoryError(path.string() + ": cannot read it (expected a run's run.json)");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw RunDirectoryError(path.string() + ": not a run.json (" + e.what() + ")");
  }
}

// The axial walls at a constant strain rate after a ramp, until the axial strain.
void load_monotonically(const TriaxialSpec& t, Scene& shear) {
  for (int w : {kZMin, kZMax}) {
    WallSpec& z = shear.walls[w];
    z = {WallControl::velocity};
    z.strain_rate = t.strain_rate;
    z.inertial_number = t.strain_rate > 0.0 ? 0.0 : t.inertial_number;
    z.ramp_strain = t.ramp_strain;
  }
  shear.until = {StopCondition::Kind::axial_strain, t.axial_strain};
}

// The axial walls by the cycle (servo walls whose target it moves, or velocity walls whose speed
// it sets), until liquefied or the cycles are done.
void load_cyclically(const TriaxialSpec& t, Scene& shear) {
  const CyclicSpec& c = *t.cyclic;
  const bool stress = c.control == AxialCycle::Control::stress;
  for (int w : {kZMin, kZMax})
    shear.walls[w] = stress ? WallSpec{WallControl::servo, t.stress} : WallSpec{WallControl::velocity};
  // sigma'_c is the confining stress: the water starts the shear at u = 0.
  shear.cycle = AxialCycle{c.control, stress ? t.stress : 0.0,
                           stress ? 2.0 * c.csr * t.stress : c.strain_amplitude, c.frequency};
  shear.until = {StopCondition::Kind::liquefaction};
  shear.until.p_eff_below = c.liquefied_below * t.stress;
  shear.until.double_amplitude = stress ? c.double_amplitude : 0.0;  // strain control sets the range
  shear.until.cycles = c.cycles;
}

// run.json's "triaxial": the protocol's settings, a monotonic shear's strain rate as it ran
// (from the shear's run.json, `info`).
nlohmann::json describe_shear(const TriaxialSpec& t, const nlohmann::json& info) {
  nlohmann::json out = {{"stress", t.stress}, {"compression_mu", t.compression_mu},
                        {"lateral", t.constant_volume ? "constant_volume" : "servo"},
                        {"mode", t.cyclic ? "cyclic" : "monotonic"}};
  if (t.cyclic) {
    const CyclicSpec& c = *t.cyclic;
    out["cyclic"] = {{"control", c.control == AxialCycle::Control::stress ? "stress" : "strain"},
                     {"csr", c.csr}, {"strain_amplitude", c.strain_amplitude},
                     {"frequency", c.frequency}, {"cycles", c.cycles},
                     {"liquefied_below", c.liquefied_below}, {"double_amplitude", c.double_amplitude}};
    return out;
  }
  out.update({{"inertial_number", t.strain_rate > 0 ? 0.0 : t.inertial_number},
              {"strain_rate", info["walls"]["z_max"]["velocity"].get<double>() * 2.0 /
                                  info["box"]["reference_length"][2].get<double>()},
              {"axial_strain", t.axial_strain}, {"ramp_strain", t.ramp_strain}});
  return out;
}

}  // namespace

StageScenes stage_scenes(const Scene& scene) {
  const TriaxialSpec& t = *scene.triaxial;
  StageScenes out{scene, scene};
  Scene& c = out.compression;
  c.triaxial.reset();
  c.pore_water.reset();  // the water comes in with the shear
  c.material.mu = t.compression_mu;
  for (WallSpec& w : c.walls) w = {WallControl::servo, t.stress};
  c.steps = t.compression_steps;
  c.until.kind = StopCondition::Kind::equilibrium;
  c.equilibrium = t.equilibrium;
  c.damping = t.compression_damping;
  c.affine = t.affine_compression;
  if (t.compression_interval) c.output_interval = t.compression_interval;

  Scene& s = out.shear;
  s.triaxial.reset();
  for (int w = 0; w < kWalls; ++w) {
    if (Box::axis(w) == kAxialAxis) continue;
    // A constant-volume wall keeps the confining stress as its target only to scale the inertial
    // number's strain rate (scene_setup.cpp); it does not hold it.
    s.walls[w] = {t.constant_volume ? WallControl::constant_volume : WallControl::servo, t.stress};
  }
  s.steps = t.shear_steps ? t.shear_steps : Scene::kNoStepLimit;
  if (t.cyclic) load_cyclically(t, s);
  else load_monotonically(t, s);
  if (!s.output_interval) s.output_interval = kShearInterval;
  return out;
}

fs::path compressed_sample(const Scene& scene, const fs::path& run_dir) {
  const fs::path dir = fs::exists(run_dir / "compression" / "run.json") ? run_dir / "compression" : run_dir;
  const nlohmann::json info = read_json(dir / "run.json");
  const std::string status = info.value("/outcome/status"_json_pointer, std::string());
  if (status != "equilibrium")
    throw RunDirectoryError((dir / "run.json").string() + ": expected a compressed sample at rest " +
                            "(outcome 'equilibrium'), got '" + status + "'");
  // The sample must be the one the scene describes, or the study would compare different sands.
  const TriaxialSpec& t = *scene.triaxial;
  auto differs = [&](const std::string& key, const std::string& kept, const std::string& asked) {
    throw SceneError(scene.path + ": key '" + key + "': expected the compressed sample's " + kept +
                     " (" + (dir / "run.json").string() + "), got " + asked);
  };
  auto same = [&](const std::string& key, double asked, const nlohmann::json::json_pointer& at) {
    if (!info.contains(at)) differs(key, "(absent)", digits(asked, 6));
    const double kept = info.at(at).get<double>();
    if (asked != kept) differs(key, digits(kept, 6), digits(asked, 6));
  };
  same("seed", static_cast<double>(scene.seed), "/seed"_json_pointer);
  if (scene.grains.kind == GrainSource::Kind::file) {
    const std::string kept = info.value("/grains/file"_json_pointer, std::string());
    std::error_code ignored;  // a file gone since: compare the names as written
    if (fs::weakly_canonical(kept, ignored) != fs::weakly_canonical(scene.grains.file, ignored))
      differs("grains.file", kept.empty() ? "(none)" : kept, scene.grains.file);
  }
  if (scene.grains.kind == GrainSource::Kind::generate) {
    const nlohmann::json grading = scene.grains.grading ? describe(*scene.grains.grading) : nlohmann::json();
    const nlohmann::json kept = info.value("/grains/grading"_json_pointer, nlohmann::json());
    if (grading != kept)
      differs("grains.sieve or grains.lognormal", kept.is_null() ? "(none: radius)" : "grading " + kept.dump(),
              grading.is_null() ? "(none: radius)" : "grading " + grading.dump());
    same("grains.count", static_cast<double>(scene.grains.count), "/grains/count"_json_pointer);
    same("grains.radius (smallest)", scene.grains.radius_min, "/grains/radius/0"_json_pointer);
    same("grains.radius (largest)", scene.grains.radius_max, "/grains/radius/1"_json_pointer);
    same("grains.solid_fraction", scene.grains.solid_fraction, "/grains/solid_fraction"_json_pointer);
  }
  same("grains.density", scene.grains.density, "/grains/density"_json_pointer);
  same("compression.mu", t.compression_mu, "/material/mu"_json_pointer);
  same("compression.stress", t.stress, "/walls/z_max/target_stress"_json_pointer);
  same("compression.damping", t.compression_damping, "/run/damping"_json_pointer);
  const bool affine = info.value("/walls/affine"_json_pointer, false);
  if (affine != t.affine_compression)
    differs("compression.method", affine ? "affine" : "walls", t.affine_compression ? "affine" : "walls");
  return dir / "checkpoint.h5";
}

RunResult run_triaxial(const Scene& scene, const RunOptions& options,
                       const std::optional<fs::path>& from, std::ostream& log) {
  const fs::path dir = options.out_dir, compression_dir = dir / "compression";
  const bool continues_shear = options.restart && continues_run(*options.restart, dir);
  const bool continues_compression = options.restart && continues_run(*options.restart, compression_dir);
  if (options.restart && !fs::exists(*options.restart))
    throw RunDirectoryError(options.restart->string() + ": no such checkpoint file (a run killed " +
                            "before its first checkpoint starts again: run it without --restart)");
  if (options.restart && !continues_shear && !continues_compression)
    throw RunDirectoryError(options.restart->string() + ": a triaxial run continues its own " +
                            "checkpoints (" + (dir / "checkpoint.h5").string() + " or " +
                            (compression_dir / "checkpoint.h5").string() +
                            "); --from RUN shears another run's compressed sample");
  if (!options.overwrite && !options.restart &&
      (fs::exists(dir / "run.json") || fs::exists(compression_dir / "run.json")))
    throw RunDirectoryError(dir.string() + " holds a run already (run.json): expected a new " +
                            "directory, its own checkpoint to continue, or --overwrite");
  check_memory(scene);  // the shear's, with its pore water, before the compression starts
  const StageScenes stages = stage_scenes(scene);
  RunOptions stage = options;
  stage.overwrite = true;  // checked above for the run as a whole

  // The compressed sample the shear shears (run.json names it), also when the shear continues
  // its own checkpoint (a continuation of a --from run says RUN again, or names the checkpoint).
  fs::path sample;
  if (from) {
    sample = compressed_sample(scene, *from);
  } else if (continues_shear) {
    sample = fs::exists(compression_dir / "checkpoint.h5") ? compression_dir / "checkpoint.h5" : *options.restart;
  } else {
    log << "quicksand: stage 1/2: isotropic compression to " << scene.triaxial->stress
        << " Pa with mu0 = " << scene.triaxial->compression_mu << " -> " << compression_dir.string() << "\n";
    stage.out_dir = compression_dir;
    stage.restart = continues_compression ? options.restart : std::nullopt;
    // The compression's snapshots, checkpoint and series are in compression/, the shear's in DIR.
    stage.outputs = options.compression_outputs;
    const RunResult compressed = run_scene(stages.compression, stage, log);
    if (compressed.outcome != RunOutcome::equilibrium) {
      RunResult r = compressed;
      if (r.outcome == RunOutcome::completed) {
        r.outcome = RunOutcome::not_at_rest;
        r.message = "the compression did not come to rest in " + std::to_string(r.steps) +
                    " steps (compression.steps): " + r.message.substr(std::min(r.message.find("not at rest"), r.message.size())) +
                    ". Continue it with --restart " + (compression_dir / "checkpoint.h5").string() +
                    " or raise compression.steps";
      }
      return r;
    }
    log << "quicksand: " << compressed.message << "\n";
    sample = compression_dir / "checkpoint.h5";
  }
  stage.out_dir = dir;
  stage.restart = continues_shear ? *options.restart : sample;
  stage.outputs = options.outputs;
  log << "quicksand: stage 2/2: " << (scene.triaxial->constant_volume ? "constant-volume" : "undrained")
      << (scene.triaxial->cyclic ? " cyclic shear" : " shear to eps_z = " + digits(scene.triaxial->axial_strain))
      << " from " << stage.restart->string() << " -> " << dir.string() << "\n";
  const RunResult sheared = run_scene(stages.shear, stage, log);
  if (options.ranks && options.ranks->rank() > 0) return sheared;  // the first rank writes the files
  nlohmann::json info = read_json(dir / "run.json");
  info["triaxial"] = describe_shear(*scene.triaxial, info);
  info["triaxial"]["compressed_sample"] = fs::absolute(sample).lexically_normal().string();
  info["triaxial"]["compression_dir"] = from ? "" : compression_dir.string();
  write_atomically(dir / "run.json", [&](std::ostream& out) { out << info.dump(2) << '\n'; });
  return sheared;
}

}  // namespace quicksand
