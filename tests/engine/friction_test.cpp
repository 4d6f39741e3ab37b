// Coulomb friction as a spring-slider (docs/physics.md section 1, Eq. 6): the kernel on a hand-built
// pair, then a free grain squeezed between two fixed grains and pushed sideways.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "engine/core/contact_law.hpp"
#include "engine/core/measure.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

constexpr double kRel = 1e-12;  // relative tolerance of the kernel checks (round-off)

// Unequal radii so that the contact point is not the midpoint: lever arms differ.
constexpr double kRi = 0.8e-3, kRj = 0.5e-3, kOverlap = 1e-3 * kRj;

Vec3 rotate_z(const Vec3& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x - s * v.y, s * v.x + c * v.y, v.z};
}

// The contact point lies on the plane of the two spheres' intersection circle: the radical plane,
// where the power |x - x_i|^2 - r_i^2 equals |x - x_j|^2 - r_j^2 (a property, not the kernel's
// formula for the lever arm). Tolerance: round-off of the squares, relative to r_i^2.
void expect_on_radical_plane(const Vec3& cp, const Vec3& xi, const Vec3& xj, double ri, double rj) {
  const Vec3 a = cp - xi, b = cp - xj;
  EXPECT_NEAR(dot(a, a) - ri * ri, dot(b, b) - rj * rj, 1e-10 * ri * ri);
  EXPECT_LT(dot(a, a), ri * ri);  // inside both spheres: in the lens
}

// |a - b| within kRel of |b| (the applied force's parts carry round-off of the force's size).
void expect_vec_near(const Vec3& a, const Vec3& b, double scale) {
  EXPECT_NEAR(norm(a - b), 0.0, kRel * scale);
}

TEST(Friction, KernelSticksThenSlidesAtCoulombLimit) {
  Material m = test::paper_material(/*mu=*/0.3, /*e=*/0.2);
  const double dt = 1e-7;
  const ContactConstants c = ContactConstants::of(m, dt);
  const Vec3 xi{0.0, 0.0, 0.0}, xj{kRi + kRj - kOverlap, 0.0, 0.0};
  const double fn = m.kn * kOverlap;
  const Vec3 v{0.0, 0.01, 0.0};  // i slides along +y against j: tangential relative velocity
  Vec3 spring, rolling;
  bool slid = false;
  int stick_steps = 0;
  for (int k = 1; k <= 400; ++k) {
    PairResponse r;
    ASSERT_TRUE(evaluate_pair<false>(c, xi, xj, v, {}, {}, {}, kRi, kRj, 0.0, spring, rolling, r));
    // The normal force is the elastic kn delta alone here (no normal velocity): kn delta n.
    EXPECT_NEAR(norm(r.elastic), fn, kRel * fn);
    const double trial = m.kt * k * dt * v.y;  // |kt xi| had the spring never slid
    if (trial < (1.0 - 1e-9) * m.mu * fn) {
      // Stick: F_f = -kt xi exactly, xi the accumulated displacement.
      ++stick_steps;
      EXPECT_FALSE(r.sliding);
      expect_vec_near(r.friction, (-m.kt) * spring, fn);
      EXPECT_NEAR(spring.y, k * dt * v.y, kRel * k * dt * v.y);
    } else if (trial > (1.0 + 1e-9) * m.mu * fn) {
      // Slide: |F_f| = mu Fn opposing the motion, the spring shortened to mu Fn / kt.
      slid = true;
      EXPECT_TRUE(r.sliding);
      EXPECT_NEAR(norm(r.friction), m.mu * fn, kRel * m.mu * fn);
      EXPECT_NEAR(norm(spring), m.mu * fn / m.kt, kRel * m.mu * fn / m.kt);
      EXPECT_LT(r.friction.y, 0.0);
      // The capped spring still gives the force (both scaled by the same factor: round-off).
      EXPECT_NEAR(norm(r.friction + m.kt * spring), 0.0, kRel * m.mu * fn);
    }
  }
  EXPECT_GT(stick_steps, 100);
  EXPECT_TRUE(slid);
}

TEST(Friction, SpringKeepsItsLengthWhenTheNormalRotates) {
  Material m = test::paper_material(/*mu=*/0.3, /*e=*/0.2);
  const ContactConstants c = ContactConstants::of(m, 1e-7);
  const Vec3 xi{0.1e-3, -0.2e-3, 0.05e-3};
  const Vec3 branch{kRi + kRj - kOverlap, 0.0, 0.0};
  // A sticking spring along +y, half of the Coulomb limit.
  const double length = 0.5 * m.mu * m.kn * kOverlap / m.kt;
  Vec3 spring{0.0, length, 0.0}, rolling;
  for (const double angle : {0.3, 1.2, 0.8}) {
    // Rigidly rotate the pair about z to `angle` (no relative velocity: no increment), so the old
    // spring has a component along the new normal.
    const Vec3 xj = xi + rotate_z(branch, angle);
    PairResponse r;
    ASSERT_TRUE(evaluate_pair<false>(c, xi, xj, {}, {}, {}, {}, kRi, kRj, 0.0, spring, rolling, r));
    const Vec3 n = r.normal;
    EXPECT_NEAR(norm(spring), length, kRel * length);
    EXPECT_NEAR(dot(spring, n), 0.0, kRel * length);
    // In the xy plane, perpendicular to n, on the same side as before: (-n_y, n_x, 0) |xi|.
    EXPECT_NEAR(spring.x, -n.y * length, kRel * length);
    EXPECT_NEAR(spring.y, n.x * length, kRel * length);
    EXPECT_EQ(spring.z, 0.0);
    EXPECT_FALSE(r.sliding);
    expect_vec_near(r.friction, (-m.kt) * spring, m.kt * length);
  }
}

TEST(Friction, TorqueIsLeverArmCrossFrictionForce) {
  Material m = test::paper_material(/*mu=*/0.3, /*e=*/0.2);
  const ContactConstants c = ContactConstants::of(m, 1e-7);
  // A pair along a general direction, i moving and spinning, j spinning too.
  const Vec3 xi{0.3e-3, 0.1e-3, -0.2e-3};
  const Vec3 dir = (1.0 / std::sqrt(14.0)) * Vec3{1.0, -2.0, 3.0};
  const Vec3 xj = xi + (kRi + kRj - kOverlap) * dir;
  const Vec3 vi{0.01, 0.02, -0.005}, vj{-0.003, 0.0, 0.004};
  const Vec3 wi{10.0, -4.0, 7.0}, wj{-3.0, 8.0, 2.0};
  Vec3 spring, rolling;
  for (int k = 0; k < 50; ++k) {  // build up some spring, sticking then sliding
    PairResponse r;
    ASSERT_TRUE(evaluate_pair<false>(c, xi, xj, vi, vj, wi, wj, kRi, kRj, 0.0, spring, rolling, r));
    const Vec3 cp = xi + r.lever_i * r.normal;
    expect_on_radical_plane(cp, xi, xj, kRi, kRj);
    const Vec3 ti = cross(cp - xi, r.friction), tj = cross(cp - xj, -r.friction);
    const double scale = kRi * norm(r.friction);
    EXPECT_NEAR(norm(r.torque_i - ti), 0.0, kRel * scale) << "step " << k;
    EXPECT_NEAR(norm(r.torque_j - tj), 0.0, kRel * scale) << "step " << k;
  }
}

// A free grain squeezed between two fixed grains along x (overlap delta at each contact), pushed
// along y with speed v0. Equal radii R. The friction springs of the two contacts act in parallel:
// stiffness 2 kt, omega = sqrt(2 kt / m); sticking while kt * (v0 / omega) < mu kn delta.
struct Squeeze {
  double max_y = 0.0;       // first turning point of y (m)
  double min_after = 1e9;   // smallest y after the first turning point
  double max_after = -1e9;  // largest y after it
  double mean_y = 0.0;      // over the run
  double energy0 = 0.0, energy_at_turn = 0.0, energy_max_dev = 0.0;
  double max_spring = 0.0;  // largest |xi| of the two contacts
};

constexpr double kR = 1.0e-3, kDelta = 2.0e-3 * kR;

Squeeze squeeze(double mu, double v0, int steps) {
  const test::SingleThread serial;
  Simulation s;
  s.material = test::paper_material(mu, /*e=*/0.2);
  s.grains.add(0, {0.0, 0.0, 0.0}, kR, test::kDensity);
  s.grains.add(1, {2.0 * kR - kDelta, 0.0, 0.0}, kR, test::kDensity, /*fixed=*/true);
  s.grains.add(2, {-(2.0 * kR - kDelta), 0.0, 0.0}, kR, test::kDensity, /*fixed=*/true);
  s.box = Box::around({-10 * kR, -10 * kR, -10 * kR}, {10 * kR, 10 * kR, 10 * kR});
  s.dt = stable_step(s.grains, s.material).dt_crit / 20.0;  // ~200 steps per oscillation
  s.skin = 0.1 * kR;
  s.prepare(false);
  s.grains.velocity[0] = {0.0, v0, 0.0};
  s.refresh_forces();
  Squeeze q;
  q.energy0 = energies(s).total();
  bool turned = false;
  double previous_vy = v0;
  for (int k = 0; k < steps; ++k) {
    s.advance();
    const double y = s.grains.position[0].y, vy = s.grains.velocity[0].y;
    const double e = energies(s).total();
    q.energy_max_dev = std::max(q.energy_max_dev, std::abs(e - q.energy0) / q.energy0);
    q.mean_y += y / steps;
    for (const Vec3& sp : s.contacts().tangential_springs()) q.max_spring = std::max(q.max_spring, norm(sp));
    if (!turned && vy <= 0.0 && previous_vy > 0.0) {
      turned = true;
      q.max_y = y;
      q.energy_at_turn = e;
    } else if (turned) {
      q.min_after = std::min(q.min_after, y);
      q.max_after = std::max(q.max_after, y);
    }
    previous_vy = vy;
  }
  EXPECT_TRUE(turned);
  return q;
}

double grain_mass() { return test::kDensity * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR; }

TEST(Friction, SqueezedGrainSticksAndOscillates) {
  const Material m = test::paper_material(0.5, 0.2);
  const double omega = std::sqrt(2.0 * m.kt / grain_mass());
  const double cap_length = m.mu * m.kn * kDelta / m.kt;  // spring length at the Coulomb limit
  const double v0 = 0.5 * cap_length * omega;             // amplitude half the limit: sticks
  const Squeeze q = squeeze(m.mu, v0, 1200);               // ~6 periods
  // Amplitude v0 / omega: tolerance 1% (the normal forces' tilt changes the stiffness by
  // delta / 2R = 1e-3, and the turning point is sampled every 1/200 period: 1.2e-4).
  EXPECT_NEAR(q.max_y, v0 / omega, 1e-2 * v0 / omega);
  // Bounded elastic oscillation about y = 0, no slip: it comes back to -A, its mean stays near 0.
  EXPECT_NEAR(q.min_after, -v0 / omega, 1e-2 * v0 / omega);
  EXPECT_LT(q.max_after, 1.01 * v0 / omega);
  EXPECT_LT(std::abs(q.mean_y), 2e-2 * v0 / omega);
  EXPECT_LT(q.max_spring, 0.51 * cap_length);
  // Sticking stores and returns the energy: conserved to the integrator's error (tolerance 1e-3;
  // the normal dashpot sees only the second-order normal motion).
  EXPECT_LT(q.energy_max_dev, 1e-3);
  std::printf("stick: amplitude %.4e (expected %.4e), energy deviation %.2e\n", q.max_y, v0 / omega,
              q.energy_max_dev);
}

TEST(Friction, SqueezedGrainSlidesAndDissipates) {
  const Material m = test::paper_material(0.5, 0.2);
  const double mass = grain_mass();
  const double omega = std::sqrt(2.0 * m.kt / mass);
  const double fn = m.kn * kDelta;
  const double sc = m.mu * fn / m.kt;  // spring length at the Coulomb limit
  const double v0 = 3.0 * sc * omega;  // three times the sticking limit
  const Squeeze q = squeeze(m.mu, v0, 2000);
  // Energy balance to the first stop: 1/2 m v0^2 = 2 (1/2 kt sc^2 + mu Fn (y_max - sc)) (each
  // contact's spring loads to the limit over sc, then slides at mu Fn). Tolerance 1% (the normal
  // forces' tilt and the change of overlap at y ~ 5e-3 R are below 1e-3).
  const double y_max = sc + (0.5 * mass * v0 * v0 - m.kt * sc * sc) / (2.0 * m.mu * fn);
  EXPECT_NEAR(q.max_y, y_max, 1e-2 * y_max);
  // The work of sliding is lost: E(turn) = E(0) - 2 mu Fn (y_max - sc), 1% of E(0).
  const double lost = 2.0 * m.mu * fn * (q.max_y - sc);
  EXPECT_NEAR(q.energy0 - q.energy_at_turn, lost, 1e-2 * q.energy0);
  EXPECT_GT(lost, 0.5 * q.energy0);
  // Then it oscillates elastically with amplitude sc about y_max - sc, on the spring it slid to
  // (tolerance 2% of sc: the unloading just reaches the limit the other way).
  EXPECT_GT(q.min_after, q.max_y - 2.0 * sc - 0.02 * sc);
  EXPECT_LT(q.max_after, q.max_y + 0.02 * sc);
  EXPECT_LT(q.max_spring, sc * (1.0 + 1e-9));
  std::printf("slide: first stop at %.5e (expected %.5e), energy lost %.4e of %.4e\n", q.max_y, y_max,
              q.energy0 - q.energy_at_turn, q.energy0);
}

}  // namespace
}  // namespace quicksand
