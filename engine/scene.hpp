// A scene file (TOML) parsed and validated into plain settings. Every error names the file, the
// line, the key and what was expected (SceneError); nothing here builds the simulation.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/material.hpp"
#include "engine/packing_file.hpp"
#include "engine/walls.hpp"

namespace quicksand {

class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct GrainSource {
  enum class Kind { generate, file, list } kind = Kind::generate;
  // generate: `count` radii uniform by number in [radius_min, radius_max], placed at random without
  // overlap in the box (given, or a cube sized for `solid_fraction`).
  std::int64_t count = 0;
  double radius_min = 0.0, radius_max = 0.0;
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
  double stress = 0.0;        // Pa, servo target, compression positive
  double inward_speed = 0.0;  // m/s, velocity control, positive towards the sample
};

struct EquilibriumCriteria {
  double stress_tolerance = 0.01;  // every servo wall within this fraction of its target
  double unbalanced = 1e-2;        // unbalanced force ratio below
  double kinetic_ratio = 1e-2;     // kinetic over elastic energy below
};

// [pore_water] (PHYSICS.md section 3): the undrained pore-water constraint on the Delaunay cells of
// the grain centres. The mesh is built from the centres at the start of the run (`build = "start"`,
// after set-up or restart) unless the restarted checkpoint holds one, which then carries on. It is
// never rebuilt during a run: the paper's strains are small, and a rebuild must conserve water
// (PHYSICS.md section 3 item 3), which no scene has needed yet; series.csv counts inverted cells
// to show when one would.
struct PoreWaterSpec {
  double kw = 10e6;              // Pa, bulk modulus of the water (Table I)
  double cells_per_part = 33.0;  // Nc, mean cells per part (the paper: 33; 3 in its conclusion)
  int seed = 1;                  // METIS seed
};

struct Scene {
  std::string path;  // the file it came from
  std::uint64_t seed = 1;
  GrainSource grains;
  Material material;
  std::optional<Vec3> box_min, box_max;  // from [box], or the packing file's header
  std::array<WallSpec, 6> walls;
  ServoSettings servo;  // max_speed 0: the speed of an inertial number 5e-3 (scene_setup.cpp)
  // [run]
  std::optional<double> dt;  // s; absent: dt_safety * dt_crit
  double dt_safety = 0.3;
  bool stability_study = false;  // lifts the refusal of dt > dt_crit
  std::int64_t steps = 0;        // steps to run (the most, with an `until` condition)
  bool until_equilibrium = false;
  EquilibriumCriteria equilibrium;
  double skin = 0.0;  // m; 0 means 0.1 R_min
  // [output]
  std::int64_t output_interval = 0;      // series rows every k steps (0: steps / 100)
  std::int64_t checkpoint_interval = 0;  // 0: only at the end
  std::int64_t snapshot_interval = 0;    // VTK snapshots every k steps; 0: only at the end
  // [limits] (PHYSICS.md section 2)
  double overlap_warn = 1e-4;   // of the smaller radius
  double overlap_stop = 1e-2;
  double energy_growth = 10.0;  // stop when E_kin + E_elastic exceeds this times (E_0 + wall work)
  std::int64_t check_interval = 100;  // steps between blow-up checks (and last-good copies)
  std::optional<PoreWaterSpec> pore_water;  // absent: a dry run, never triangulated
};

Scene load_scene(const std::string& path);
Scene parse_scene(const std::string& text, const std::string& path);  // path for messages

}  // namespace quicksand
