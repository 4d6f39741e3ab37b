// Scenes shared by the engine physics tests (docs/physics.md sections 1-2): the 5 kPa packing of
// tests/data and seeded random velocities. Header only; each test file includes what it needs.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <string>

#include "engine/core/measure.hpp"
#include "engine/scene/packing_file.hpp"
#include "engine/core/random.hpp"
#include "engine/scene/scene_setup.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"

namespace quicksand::test {

// A scene's fresh state as a run sets it up (grains, settings, sorted and listed, dt), to step by hand.
inline Simulation set_up(const Scene& scene) {
  Simulation s;
  Rng rng(scene.seed);
  build_state(scene, rng, s);
  apply_settings(scene, s);
  s.prepare();
  apply_time_step(scene, s);
  return s;
}

inline constexpr double kDensity = 3000.0;  // kg/m^3, the packing's (and the paper's)

inline Material paper_material(double mu, double restitution, double beta = 0.0, double eta = 1.0) {
  Material m;
  m.kn = 1.0e6;
  m.kt = 1.0e6;
  m.mu = mu;
  m.restitution = restitution;
  m.rolling_stiffness = beta;
  m.rolling_friction = eta;
  return m;
}

inline double min_radius(const Grains& g) {
  return *std::min_element(g.radius.begin(), g.radius.end());
}

// The dense 5 kPa packing of tests/data (2000 grains), inside its six fixed walls at 0 and L.
// dt is `fraction` of the stable step; the skin is 0.1 of the smallest radius.
inline void load_packing(Simulation& s, const Material& m, double fraction) {
  const PackingFile file = read_packing(std::string(QUICKSAND_TEST_DATA) + "/packing5k_2000.txt");
  s.material = m;
  for (std::size_t k = 0; k < file.grains.size(); ++k)
    s.grains.add(static_cast<std::int64_t>(k), file.grains[k].position, file.grains[k].radius,
                 kDensity);
  s.box = Box::around({0.0, 0.0, 0.0}, file.box.value());
  s.dt = fraction * stable_step(s.grains, s.material).dt_crit;
  s.skin = 0.1 * min_radius(s.grains);
}

// Independent Gaussian velocity components of standard deviation `speed` (m/s), and angular
// velocities of standard deviation `spin` (rad/s), from a seeded generator.
inline void randomise_velocities(Grains& g, double speed, double spin, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.fixed(i)) continue;
    g.velocity[i] = {speed * normal(rng), speed * normal(rng), speed * normal(rng)};
    g.angular_velocity[i] = {spin * normal(rng), spin * normal(rng), spin * normal(rng)};
  }
}

// Runs a scene on one thread. A step of a few hundred or thousand grains is short enough that
// OpenMP's barriers cost as much as the work, and on a loaded 2-core machine (ctest -j2, or a
// build beside it) a 2-thread team that loses a core waits a time slice at each of them: measured
// 10x slower. The results do not depend on it: threads_test checks that the run is bitwise the
// same for any number of threads.
class SingleThread {
 public:
  SingleThread() : saved_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~SingleThread() { omp_set_num_threads(saved_); }
  SingleThread(const SingleThread&) = delete;
  SingleThread& operator=(const SingleThread&) = delete;

 private:
  int saved_;
};

// One grain of radius 0.5 mm at x in the box [0, hi] (a 1 cm cube by default), at rest, dt 1e-7 s,
// Table I contacts with mu 0.2: the smallest state for tests of one mechanism. Not prepared.
inline Simulation one_grain(Vec3 hi = {0.01, 0.01, 0.01}, Vec3 x = {0.005, 0.005, 0.005}) {
  Simulation s;
  s.material = paper_material(0.2, 0.2);
  s.grains.add(0, x, 0.5e-3, kDensity);
  s.box = Box::around({0.0, 0.0, 0.0}, hi);
  s.dt = 1e-7;
  s.skin = 0.05e-3;
  return s;
}

// Local index of the grain with global id `id` (prepare() may reorder the grains).
inline std::size_t local_index(const Grains& g, std::int64_t id) {
  return static_cast<std::size_t>(std::find(g.id.begin(), g.id.end(), id) - g.id.begin());
}

// A scene of two listed grains of 1 mm radius, 0.1 mm apart, in a 1 cm box: the smallest valid
// scene, for tests that vary one table.
inline const std::string kTwoListedGrains = R"([grains]
list = [[0.002, 0.002, 0.002, 0.001], [0.0041, 0.002, 0.002, 0.001]]
[box]
size = [0.01, 0.01, 0.01]
[run]
steps = 10
)";

// A triaxial scene of ten generated grains ending in its [shear] table, for the tests of the
// protocol's keys: append the shear's keys (and any table after them).
inline const std::string kTenGrainTriaxial = R"(
[grains]
count = 10
radius = [0.45e-3, 0.9e-3]
solid_fraction = 0.3
[compression]
mu = 0.2
steps = 1000
[shear]
)";

}  // namespace quicksand::test
