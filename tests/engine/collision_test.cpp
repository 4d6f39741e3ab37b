// Head-on binary collisions of free grains (docs/physics.md section 1): with the unclipped linear
// spring-dashpot, the contact ends at delta = 0 after half a damped period, when the relative normal
// speed is exactly e times its value at impact (gamma_n from Eq. 5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/core/measure.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

struct CollisionResult {
  double restitution;       // relative normal speed after / before
  double momentum_change;   // |P_after - P_before| / (m_1 |v_1| + m_2 |v_2|) before
  std::int64_t contact_steps;
};

// Grain 0 (radius r0) at the origin moving +x, grain 1 (radius r1) to its right moving -x, both
// with speed v; no friction, restitution e; dt = dt_crit / 50.
CollisionResult collide(double r0, double r1, double e) {
  const test::SingleThread serial;
  Simulation s;
  s.material = test::paper_material(/*mu=*/0.0, e);
  const double gap = 0.02 * r1;
  s.grains.add(0, {0.0, 0.0, 0.0}, r0, test::kDensity);
  s.grains.add(1, {r0 + r1 + gap, 0.0, 0.0}, r1, test::kDensity);
  const double far = 20.0 * (r0 + r1);  // walls out of reach
  s.box = Box::around({-far, -far, -far}, {far, far, far});
  s.dt = stable_step(s.grains, s.material).dt_crit / 50.0;
  s.skin = 0.1 * std::min(r0, r1);
  s.prepare(false);
  const double v = 0.1;  // m/s, overlap at impact about 1e-3 R
  s.grains.velocity[0] = {v, 0.0, 0.0};
  s.grains.velocity[1] = {-v, 0.0, 0.0};
  s.refresh_forces();
  const Vec3 p0 = linear_momentum(s.grains);
  const double p_scale = 2.0 * v * (1.0 / s.grains.inv_mass[0] + 1.0 / s.grains.inv_mass[1]);
  const double before = dot(s.grains.velocity[0] - s.grains.velocity[1], Vec3{1.0, 0.0, 0.0});

  std::int64_t touching_steps = 0;
  bool separated = false;
  for (int step = 0; step < 200000 && !separated; ++step) {
    const StepReport r = s.advance();
    if (r.contacts.touching > 0) ++touching_steps;
    else if (touching_steps > 0) separated = true;
  }
  EXPECT_TRUE(separated);
  const double after = dot(s.grains.velocity[1] - s.grains.velocity[0], Vec3{1.0, 0.0, 0.0});
  return {after / before, norm(linear_momentum(s.grains) - p0) / p_scale, touching_steps};
}

// Tolerance: 0.5% of e (the time discretisation of the dashpot and of the contact's start and end
// at dt = dt_crit / 50, about 250 steps per contact, stays well below it).
TEST(Collision, EqualGrainsReboundWithRestitution) {
  for (const double e : {0.2, 0.5, 0.9}) {
    const CollisionResult c = collide(0.6e-3, 0.6e-3, e);
    EXPECT_NEAR(c.restitution, e, 5e-3 * e) << "e = " << e;
    EXPECT_GT(c.contact_steps, 100);
    // The pair forces are equal and opposite: momentum to round-off (1e-12 of its scale).
    EXPECT_LT(c.momentum_change, 1e-12) << "e = " << e;
    std::printf("equal grains, e = %.2f: measured %.6f (relative error %.2e), %lld contact steps\n", e,
                c.restitution, c.restitution / e - 1.0, static_cast<long long>(c.contact_steps));
  }
}

TEST(Collision, UnequalGrainsReboundWithRestitution) {
  // Radii 0.9 and 0.45 mm (the paper's extremes): mass ratio 8, m_e = m_small * 8/9.
  const double e = 0.5;
  const CollisionResult c = collide(0.9e-3, 0.45e-3, e);
  EXPECT_NEAR(c.restitution, e, 5e-3 * e);
  EXPECT_LT(c.momentum_change, 1e-12);
  std::printf("unequal grains, e = %.2f: measured %.6f (relative error %.2e), %lld contact steps\n", e,
              c.restitution, c.restitution / e - 1.0, static_cast<long long>(c.contact_steps));
}


// A grain thrown at a fixed wall: the wall's contact is a spring-dashpot with the grain's own mass
// as m_e (the wall does not move), so it rebounds with e times its speed. A wall dashpot with the
// pair's m_e = m/2 gives 0.62 at e = 0.5 (measured). Tolerance 0.5% of e at dt = dt_crit / 200
// (measured 0.1%; at dt_crit / 50 the error is 0.56% at e = 0.2, first order in dt).
double wall_rebound(double r, double e) {
  const test::SingleThread serial;
  Simulation s;
  s.material = test::paper_material(/*mu=*/0.0, e);
  const double gap = 0.02 * r, far = 20.0 * r;
  s.box = Box::around({0.0, -far, -far}, {far, far, far});
  s.grains.add(0, {r + gap, 0.0, 0.0}, r, test::kDensity);
  s.dt = stable_step(s.grains, s.material).dt_crit / 200.0;
  s.skin = 0.1 * r;
  s.prepare(false);
  const double v = 0.1;
  s.grains.velocity[0] = {-v, 0.0, 0.0};
  s.refresh_forces();
  for (int step = 0; step < 200000; ++step) {
    s.advance();
    const bool away = s.grains.velocity[0].x > 0.0 && s.grains.position[0].x > r;
    if (away) return s.grains.velocity[0].x / v;
  }
  ADD_FAILURE() << "the grain never left the wall";
  return 0.0;
}

TEST(Collision, GrainReboundsFromAFixedWallWithRestitution) {
  for (const double e : {0.2, 0.5, 0.9}) {
    const double measured = wall_rebound(0.6e-3, e);
    EXPECT_NEAR(measured, e, 5e-3 * e) << "e = " << e;
    std::printf("fixed wall, e = %.2f: measured %.6f\n", e, measured);
  }
}

}  // namespace
}  // namespace quicksand
