// A scene file (TOML) parsed and validated into plain settings. Every error names the file, the
// line, the key and what was expected (SceneError); nothing here builds the simulation.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/material.hpp"
#include "engine/scene/packing_file.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/walls.hpp"
#include "engine/scene/generator.hpp"

namespace quicksand {

class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The densest generated cloud: random placement (engine/scene/generator.cpp) jams near 0.43 for radii in
// a 1:2 range (0.44 fails), lower for equal radii; above this no cloud can be placed.
inline constexpr double kMaxCloudFraction = 0.45;

struct GrainSource {
  enum class Kind { generate, file, list } kind = Kind::generate;
  // generate: `count` radii uniform by number in [radius_min, radius_max], placed at random without
  // overlap in the box (given, or a cube sized for `solid_fraction`).
  std::int64_t count = 0;
  double radius_min = 0.0, radius_max = 0.0;
  // Or radii drawn to a grading curve by mass (`sieve` or `lognormal`); radius_min and radius_max
  // are then its ends.
  std::optional<Grading> grading;
  double solid_fraction = 0.0;
  // file / list
  std::string file;
  std::vector<PackedGrain> listed;
  std::vector<std::int64_t> fixed;  // indices of grains that never move
  double density = 3000.0;          // kg/m^3
  double max_initial_overlap = 1e-3;  // of the smaller radius: a packing at stress overlaps a little
};

struct WallSpec {
  WallControl control = WallControl::fixed;
  double stress = 0.0;        // Pa, servo target, compression positive (constant_volume: the p0 of I)
  // Velocity control: one of a speed, a strain rate of the wall's axis, or the inertial number
  // I = rate R_mean sqrt(rho / p0) that gives the rate (docs/physics.md section 5; p0 the largest
  // servo target). Both walls of an axis share its rate.
  double inward_speed = 0.0;     // m/s, positive towards the sample
  double strain_rate = 0.0;      // 1/s, compression positive
  double inertial_number = 0.0;
  double ramp_strain = 0.0;      // the speed ramps up linearly while the axis strains this much
};

struct EquilibriumCriteria {
  double stress_tolerance = 0.01;  // every servo wall within this fraction of its target
  double unbalanced = 1e-2;        // unbalanced force ratio below
  double kinetic_ratio = 1e-2;     // kinetic over elastic energy below
};

// A cyclic shear's loading and its end ([shear] mode = "cyclic", docs/physics.md section 5).
struct CyclicSpec {
  AxialCycle::Control control = AxialCycle::Control::stress;
  double csr = 0.0;               // stress control: q's amplitude is 2 csr sigma'_c (the confining stress)
  double strain_amplitude = 0.0;  // strain control: eps_z's amplitude
  double frequency = 0.0;         // Hz
  double cycles = 50.0;           // the most
  // Liquefied: p' below this fraction of sigma'_c, or (stress control) eps_z's range within one
  // cycle at least double_amplitude.
  double liquefied_below = 0.05;
  double double_amplitude = 0.05;
};

// The triaxial protocol (docs/physics.md section 5) as two stages of one run: isotropic compression of
// the grains to `stress` with friction `mu` until at rest, then undrained shearing with the
// material's friction: the pore water (if any) built on the compressed sample, the z walls at a
// constant axial strain rate, the lateral walls servo-controlled to `stress`.
struct TriaxialSpec {
  double stress = 5e3;  // Pa, the confining total stress
  // compression
  double compression_mu = 0.0;  // mu0
  std::int64_t compression_steps = 0;  // the most
  EquilibriumCriteria equilibrium;
  std::int64_t compression_interval = 0;  // series rows every k steps (0: [output] interval)
  double compression_damping = 0.0;  // 1/s, Simulation::damping while compressing (never shearing)
  // method = "affine" (the default): the grain centres follow the walls (Box::affine), so the
  // sample compacts everywhere at once and its stress is homogeneous; "walls": only the walls
  // move, and the grains jam first against them (the preparation before this option existed).
  bool affine_compression = true;
  // shear
  double inertial_number = 1e-3;  // gives the axial strain rate; or:
  double strain_rate = 0.0;       // 1/s (0: from the inertial number)
  double axial_strain = 0.01;     // shear until eps_z reaches this
  double ramp_strain = 1e-4;
  std::int64_t shear_steps = 0;   // the most (0: no limit but the strain)
  // lateral = "constant_volume": the x and y walls keep the box's volume instead of the confining
  // stress (no pore water: the usual DEM shortcut for an undrained test); "servo" (the default).
  bool constant_volume = false;
  // mode = "cyclic" (absent: "monotonic"): the axial walls load the sample by a sine instead of at a
  // constant rate, until it liquefies or has had `cycles` cycles.
  std::optional<CyclicSpec> cyclic;
};

// What ends a run before its step limit ([run] until).
struct StopCondition {
  enum class Kind { steps, equilibrium, axial_strain, liquefaction };
  Kind kind = Kind::steps;
  double axial_strain = 0.0;  // Kind::axial_strain: eps_z (from the stage's start) to stop at
  // Kind::liquefaction (a cyclic stage): at p' below p_eff_below (Pa), at eps_z's range within
  // one cycle reaching double_amplitude (0: not asked), or after `cycles` cycles.
  double p_eff_below = 0.0;
  double double_amplitude = 0.0;
  double cycles = 0.0;
  bool is(Kind k) const { return kind == k; }
  const char* name() const;  // the scene's word: "steps", "equilibrium", "axial_strain", "liquefaction"
};

struct Scene {
  std::string path;  // the file it came from
  std::uint64_t seed = 1;
  GrainSource grains;
  Material material;
  std::optional<Vec3> box_min, box_max;  // from [box], or the packing file's header
  std::array<WallSpec, kWalls> walls;
  ServoSettings servo;  // max_speed 0: the speed of an inertial number 5e-3 (scene_setup.cpp)
  bool affine = false;  // [walls] affine: the grain centres follow the walls (Box::affine)
  std::optional<AxialCycle> cycle;  // a cyclic shear's axial loading (its start_step: the runner's)
  // [run]
  std::optional<double> dt;  // s; absent: dt_safety * dt_crit
  double dt_safety = 0.3;
  bool stability_study = false;  // lifts the refusal of dt > dt_crit
  std::int64_t steps = 0;        // steps to run (the most, with an `until` condition)
  static constexpr std::int64_t kNoStepLimit = std::numeric_limits<std::int64_t>::max() / 2;  // `until` alone bounds it
  StopCondition until;
  EquilibriumCriteria equilibrium;  // what `until = "equilibrium"` asks of the sample
  double skin = 0.0;  // m; 0 means 0.1 R_min
  double damping = 0.0;  // 1/s, Simulation::damping (a triaxial scene: [compression] damping)
  // [output]
  std::int64_t output_interval = 0;      // series rows every k steps (0: steps / 100)
  std::int64_t checkpoint_interval = 0;  // 0: only at the end
  std::int64_t snapshot_interval = 0;    // VTK snapshots every k steps; 0: only at the end
  // [limits] (docs/physics.md section 2)
  double overlap_warn = 1e-3;   // of the smaller radius: 10x the paper's regime (results may depend on kn)
  double overlap_stop = 1e-2;
  double energy_growth = 10.0;  // stop when E_kin + E_elastic exceeds this times (E_0 + wall work)
  std::int64_t check_interval = 100;  // steps between blow-up checks (and last-good copies)
  std::optional<PoreWaterSpec> pore_water;  // absent: a dry run, never triangulated
  // Present: [compression] and [shear] replace [walls] and the stop condition of [run]; the
  // stages are derived by stage_scenes() (engine/protocol/triaxial.hpp).
  std::optional<TriaxialSpec> triaxial;
};

Scene load_scene(const std::string& path);
Scene parse_scene(const std::string& text, const std::string& path);  // path for messages

}  // namespace quicksand
