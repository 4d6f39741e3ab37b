// Conservation laws of the integrator and the contact law (docs/physics.md sections 1-2).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "engine/core/measure.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

struct Drift {
  double max_relative;  // max |E(t) - E(0)| / E(0) over the run
  double final_relative;
  double elastic0, kinetic0;
};

// The undamped, frictionless dense packing in its fixed walls, with random velocities whose kinetic
// energy is about the stored elastic energy.
Drift packing_energy_drift(double fraction, int steps) {
  const test::SingleThread serial;
  Simulation s;
  test::load_packing(s, test::paper_material(/*mu=*/0.0, /*e=*/1.0), fraction);
  s.prepare();
  const Energies at_rest = energies(s);
  const double elastic = at_rest.contact + at_rest.wall;
  double mass = 0.0;  // of all the grains
  for (double im : s.grains.inv_mass) mass += 1.0 / im;
  // Kinetic energy 3/2 M sigma^2 = elastic.
  test::randomise_velocities(s.grains, std::sqrt(2.0 * elastic / (3.0 * mass)), 0.0, 20240611);
  s.refresh_forces();
  const Energies e0 = energies(s);
  Drift d{0.0, 0.0, elastic, e0.kinetic};
  for (int k = 0; k < steps; ++k) {
    s.advance();
    const double rel = std::abs(energies(s).total() - e0.total()) / e0.total();
    d.max_relative = std::max(d.max_relative, rel);
    d.final_relative = rel;
  }
  return d;
}

// A free cloud of equal grains (no wall within reach), random velocities and spins, friction,
// damping and rolling resistance.
struct CloudRun {
  double p_error, l_error;         // max drift over the run over the momentum scales
  double max_energy_rise;          // max E(k+1) - E(k) over E(0)
  double energy_loss;              // 1 - E(end) / E(0)
  std::int64_t max_touching;
  double max_overlap;             // largest overlap / radius seen
};

CloudRun free_cloud(double beta, int steps) {
  const test::SingleThread serial;
  constexpr double r = 0.6e-3;
  constexpr int n = 300;
  Simulation s;
  s.material = test::paper_material(/*mu=*/0.3, /*e=*/0.5, beta, /*eta=*/1.0);
  // Random sequential addition in a cube of solid fraction ~0.3, centred on the origin.
  const double side = std::cbrt(n * 4.0 / 3.0 * std::numbers::pi * r * r * r / 0.3);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5 * side + r, 0.5 * side - r);
  while (static_cast<int>(s.grains.size()) < n) {
    const Vec3 x{u(rng), u(rng), u(rng)};
    bool free = true;
    for (const Vec3& y : s.grains.position) free = free && norm2(x - y) > 4.0 * r * r;
    if (free) s.grains.add(static_cast<std::int64_t>(s.grains.size()), x, r, test::kDensity);
  }
  const double far = side;  // grains travel less than a few diameters
  s.box = Box::around({-far, -far, -far}, {far, far, far});
  s.dt = 0.3 * stable_step(s.grains, s.material).dt_crit;
  s.skin = 0.1 * r;
  s.prepare();
  const double speed = 1.0;
  test::randomise_velocities(s.grains, speed, speed / r, 99);
  // Plus a uniform contraction towards the centre (up to 5 m/s at the cube's faces), so that the
  // cloud collapses into a cluster with lasting contacts as well as binary collisions.
  for (std::size_t i = 0; i < s.grains.size(); ++i)
    s.grains.velocity[i] -= (10.0 / side) * s.grains.position[i];
  s.refresh_forces();
  // Scales: sum of |m v| and sum of |m x cross v| + |I w| (origin at the cloud's centre).
  double p_scale = 0.0, l_scale = 0.0;
  for (std::size_t i = 0; i < s.grains.size(); ++i) {
    const double m = 1.0 / s.grains.inv_mass[i];
    p_scale += m * norm(s.grains.velocity[i]);
    l_scale += m * norm(cross(s.grains.position[i], s.grains.velocity[i])) +
               norm(s.grains.angular_velocity[i]) / s.grains.inv_inertia[i];
  }
  const Vec3 p0 = linear_momentum(s.grains), l0 = angular_momentum(s.grains);
  const double e0 = energies(s).total();
  CloudRun c{0, 0, 0, 0, 0, 0};
  double previous = e0;
  for (int k = 0; k < steps; ++k) {
    const StepReport rep = s.advance();
    c.max_touching = std::max(c.max_touching, rep.contacts.touching);
    c.max_overlap = std::max(c.max_overlap, rep.contacts.max_overlap_ratio);
    c.p_error = std::max(c.p_error, norm(linear_momentum(s.grains) - p0) / p_scale);
    c.l_error = std::max(c.l_error, norm(angular_momentum(s.grains) - l0) / l_scale);
    const double e = energies(s).total();
    c.max_energy_rise = std::max(c.max_energy_rise, (e - previous) / e0);
    previous = e;
  }
  c.energy_loss = 1.0 - previous / e0;
  for (int w = 0; w < Box::kWalls; ++w) EXPECT_EQ(s.box.walls[w].contacts, 0);
  return c;
}

// (a) Undamped (e = 1), frictionless dense packing in fixed walls: velocity Verlet keeps the total
// energy (kinetic + contact + wall springs) within a bounded O(dt^2) error, no drift. Measured
// (max over 1e4 steps): 7.4e-4 at 0.3 dt_crit, 3.3e-4 at 0.2, 8.2e-5 at 0.1, 2.0e-5 at 0.05, the
// error settling to its plateau within ~500 steps. 0.08 dt_crit (about 5e-5) leaves a factor 2 to
// the asked tolerance of 1e-4 relative.
TEST(Conservation, UndampedPackingConservesEnergy) {
  const Drift d = packing_energy_drift(/*fraction=*/0.08, /*steps=*/10000);
  EXPECT_GT(d.kinetic0, 0.5 * d.elastic0);  // the kinetic energy is comparable to the elastic one
  EXPECT_LT(d.kinetic0, 2.0 * d.elastic0);
  EXPECT_LT(d.max_relative, 1e-4);
  std::printf("energy error over 1e4 steps at 0.08 dt_crit: max %.3e, final %.3e\n", d.max_relative,
              d.final_relative);
}

// (b) A free, colliding cloud with friction, damping and (equal-radius) rolling resistance: every
// pair force is equal and opposite and every pair's torques balance the moment of its forces, so
// the momenta are conserved to round-off. Tolerance 1e-12 of the scales sum |m v| and
// sum |m x cross v| + |I w| (measured: below 1e-15). Damping and sliding only remove energy: the
// total never rises from one step to the next (beyond round-off, 1e-12 of E(0)).
TEST(Conservation, FreeCloudConservesMomentaAndLosesEnergy) {
  for (const double beta : {0.0, 0.12}) {
    const CloudRun c = free_cloud(beta, 3000);
    EXPECT_LT(c.p_error, 1e-12) << "beta = " << beta;
    EXPECT_LT(c.l_error, 1e-12) << "beta = " << beta;
    EXPECT_LE(c.max_energy_rise, 1e-12) << "beta = " << beta;
    EXPECT_GT(c.energy_loss, 0.5) << "beta = " << beta;  // the cloud did collide (measured ~0.95)
    EXPECT_GT(c.max_touching, 50) << "beta = " << beta;
    std::printf("free cloud, beta %.2f: momentum %.2e, angular momentum %.2e, max energy rise %.2e, "
                "energy lost %.3f, max contacts %lld\n",
                beta, c.p_error, c.l_error, c.max_energy_rise, c.energy_loss,
                static_cast<long long>(c.max_touching));
  }
}

}  // namespace
}  // namespace quicksand
