// Rolling resistance (docs/physics.md section 1, Eqs. 7-9): v_r = R_e (w_i - w_j) x n drives a spring
// beta kt capped at eta mu |F_n|; torques R_i n x F_r on i and -R_j n x F_r on j (own radii).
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

TEST(Rolling, KernelSpringThenCapAtEtaMuRFn) {
  const Material m = test::paper_material(/*mu=*/0.3, /*e=*/0.2, /*beta=*/0.12, /*eta=*/1.0);
  const double dt = 1e-7;
  const ContactConstants c = ContactConstants::of(m, dt);
  const double ri = 0.8e-3, rj = 0.5e-3, overlap = 1e-3 * rj;
  const Vec3 xi{0.0, 0.0, 0.0}, xj{ri + rj - overlap, 0.0, 0.0};
  const double d = norm(xj - xi), fn = m.kn * overlap, re = ri * rj / (ri + rj);
  // The radical plane's distance from x_i (the kernel's lever arm is checked against the plane's
  // property by Friction.TorqueIsLeverArmCrossFrictionForce).
  const double a = 0.5 * (ri * ri - rj * rj + d * d) / d;
  // Counter-rotation about z with no slip at the contact point (a w_i + (d - a) w_j = 0): the
  // relative rotation drives the rolling spring alone, friction stays (to round-off) zero.
  const Vec3 wi{0.0, 0.0, 120.0};
  const Vec3 wj = (-a / (d - a)) * wi;
  const Vec3 n{1.0, 0.0, 0.0};
  const double rate = re * norm(cross(wi - wj, n));  // |v_r|, m/s
  const double cap = m.rolling_friction * m.mu * fn;  // eta mu |F_n|, N
  Vec3 tangential, rolling;
  int below = 0, capped = 0;
  for (int k = 1; k <= 300; ++k) {
    PairResponse r;
    ASSERT_TRUE(evaluate_pair<true>(c, xi, xj, {}, {}, wi, wj, ri, rj, 0.0, tangential, rolling, r));
    EXPECT_LT(norm(r.friction), 1e-9 * cap);
    const Vec3 friction_torque = cross(r.lever_i * r.normal, r.friction);
    const Vec3 roll_i = r.torque_i - friction_torque;
    const Vec3 roll_j = r.torque_j - cross((r.lever_i - d) * r.normal, -r.friction);
    // The rolling moment opposes the relative rotation, and is normal to n.
    EXPECT_LT(dot(roll_i, wi - wj), 0.0);
    EXPECT_NEAR(dot(roll_i, n), 0.0, kRel * norm(roll_i));
    // Own radii: the moment on j is -(R_j / R_i) that on i (not an exact pair when R_i != R_j).
    EXPECT_NEAR(norm(roll_j + (rj / ri) * roll_i), 0.0, kRel * norm(roll_i));
    const double trial = m.rolling_stiffness * m.kt * k * dt * rate;
    if (trial < (1.0 - 1e-9) * cap) {
      // Guard: the spring's law as the kernel writes it, |M| = R_i beta kt |xi_r|, xi_r the
      // accumulated R_e (w_i - w_j) x n dt. Verified by SpinningGrainBrakedByFrictionAndRolling-
      // Moments, StickingSpinOscillatesWithFrictionAndRollingStiffness (equal radii) and
      // SmallGrainBrakedWithItsOwnRadius.
      ++below;
      EXPECT_NEAR(norm(rolling), k * dt * rate, kRel * k * dt * rate);
      EXPECT_NEAR(norm(roll_i), ri * m.rolling_stiffness * m.kt * norm(rolling),
                  kRel * norm(roll_i));
    } else if (trial > (1.0 + 1e-9) * cap) {
      ++capped;  // slider: |M| = eta mu R_i Fn, spring shortened to eta mu Fn / (beta kt)
      EXPECT_NEAR(norm(roll_i), ri * cap, kRel * ri * cap);
      EXPECT_NEAR(norm(rolling), cap / (m.rolling_stiffness * m.kt),
                  kRel * cap / (m.rolling_stiffness * m.kt));
    }
  }
  EXPECT_GT(below, 100);
  EXPECT_GT(capped, 100);
}

// A free grain of radius r (default kR) squeezed between two fixed grains of radius r_fixed along x
// (overlap kDelta each), spinning about z.
constexpr double kR = 1.0e-3, kDelta = 2.0e-3 * kR;

struct Spinner {
  Simulation s;
  double inertia;
  Spinner(const Material& m, double w0, double dt_fraction, double r = kR, double r_fixed = kR) {
    s.material = m;
    const double d = r + r_fixed - kDelta;
    s.grains.add(0, {0.0, 0.0, 0.0}, r, test::kDensity);
    s.grains.add(1, {d, 0.0, 0.0}, r_fixed, test::kDensity, /*fixed=*/true);
    s.grains.add(2, {-d, 0.0, 0.0}, r_fixed, test::kDensity, /*fixed=*/true);
    s.box = Box::around({-10 * kR, -10 * kR, -10 * kR}, {10 * kR, 10 * kR, 10 * kR});
    s.dt = dt_fraction * stable_step(s.grains, s.material).dt_crit;
    s.skin = 0.1 * kR;
    s.prepare(false);
    s.grains.angular_velocity[0] = {0.0, 0.0, w0};
    s.refresh_forces();
    inertia = 1.0 / s.grains.inv_inertia[0];
  }
  double w() const { return s.grains.angular_velocity[0].z; }
};

// Spinning fast, both springs slide from the first steps: each contact brakes the spin with the
// friction moment a mu Fn (a = d/2, the lever) plus the rolling moment eta mu R Fn, so
// w falls linearly and stops at t = I w0 / (2 mu Fn (a + eta R)). Tolerance 0.2% (the springs
// load to their caps in 1-2 steps of the ~2700; the stop is interpolated between steps; measured
// 1e-4 and 2.3e-4).
double stop_time(double beta, double* torque_mid, double r = kR, double r_fixed = kR) {
  const test::SingleThread serial;
  const Material m = test::paper_material(/*mu=*/0.3, /*e=*/0.2, beta, /*eta=*/1.0);
  const double w0 = 1.0e5;  // rad/s
  Spinner sp(m, w0, 0.05, r, r_fixed);
  double previous = sp.w(), t_stop = -1.0;
  for (int k = 0; k < 20000 && t_stop < 0.0; ++k) {
    sp.s.advance();
    const double w = sp.w();
    EXPECT_LT(w, previous) << "the spin must slow down, step " << k;
    if (w <= 0.0) t_stop = sp.s.time - sp.s.dt * w / (w - previous);
    if (torque_mid && previous > 0.5 * w0 && w <= 0.5 * w0) *torque_mid = sp.s.grains.torque[0].z;
    previous = w;
  }
  EXPECT_GT(t_stop, 0.0);
  return t_stop;
}

TEST(Rolling, SpinningGrainBrakedByFrictionAndRollingMoments) {
  const Material m = test::paper_material(0.3, 0.2);
  const double fn = m.kn * kDelta;
  const double a = 0.5 * (2.0 * kR - kDelta);
  const double mass = test::kDensity * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
  const double inertia = 0.4 * mass * kR * kR, w0 = 1.0e5;
  for (const double beta : {0.0, 0.12}) {
    const double moment = 2.0 * m.mu * fn * (a + (beta > 0.0 ? 1.0 : 0.0) * kR);
    double torque_mid = 0.0;
    const double t = stop_time(beta, &torque_mid);
    EXPECT_NEAR(t, inertia * w0 / moment, 2e-3 * inertia * w0 / moment) << "beta = " << beta;
    // At the slider limits the braking moment is exactly 2 mu Fn (a + eta R), opposing the spin
    // (1e-9 relative: symmetric geometry, capped springs).
    EXPECT_NEAR(torque_mid, -moment, 1e-9 * moment) << "beta = " << beta;
    std::printf("beta %.2f: stop after %.5e s (expected %.5e), braking moment %.5e N m\n", beta, t,
                inertia * w0 / moment, -torque_mid);
  }
}

// Unequal radii: a grain of 0.5 mm spinning between fixed grains of 1 mm. Each contact brakes it by
// mu Fn a_i through the lever a_i = 0.498666 mm (its centre to the radical plane, by hand) plus the
// rolling moment eta mu Fn R_i with its own radius R_i = 0.5 mm (Eq. 9): a moment with the other
// grain's radius (1 mm) or R_e (0.333 mm) would stop it 1.5x sooner or 1.2x later. The springs
// load to their caps first, the rolling one over eta mu Fn / (beta kt R_e w0) = 0.15 us of the 13 us
// (R_e = 1/3 mm), the friction one over mu Fn / (kt a w0): each ramp delays the stop by half its
// time times its share of the moment (0.3%, added). Tolerance 0.2%.
TEST(Rolling, SmallGrainBrakedWithItsOwnRadius) {
  const Material m = test::paper_material(/*mu=*/0.3, /*e=*/0.2, /*beta=*/0.12, /*eta=*/1.0);  // stop_time's
  const double r = 0.5 * kR, fn = m.kn * kDelta, a = 0.49866622e-3, r_e = kR / 3.0;
  const double mass = test::kDensity * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double inertia = 0.4 * mass * r * r, w0 = 1.0e5;
  const double moment = 2.0 * m.mu * fn * (a + r);
  const double ramp_rolling = m.rolling_friction * m.mu * fn / (m.rolling_stiffness * m.kt * r_e * w0);
  const double ramp_friction = m.mu * fn / (m.kt * a * w0);
  const double expected = inertia * w0 / moment + 0.5 * ramp_rolling * r / (a + r) + 0.5 * ramp_friction * a / (a + r);
  ASSERT_TRUE(std::isfinite(expected));
  double torque_mid = 0.0;
  const double t = stop_time(m.rolling_stiffness, &torque_mid, r, kR);
  EXPECT_NEAR(t, expected, 2e-3 * expected);
  EXPECT_NEAR(torque_mid, -moment, 1e-6 * moment);
  std::printf("R 0.5 mm between 1 mm grains: stop after %.5e s (expected %.5e), braking moment %.5e N m\n",
              t, expected, -torque_mid);
}

// Sticking (e = 1, mu = 0.5, small spin): a torsional oscillator about z whose stiffness is
// 2 (kt a^2 + beta kt R R_e): the friction spring (xi = a theta) acts through the lever a, the
// rolling spring (xi_r = R_e theta) through the own radius R. The period must match.
struct Oscillation {
  double period;            // from the zero crossings of w
  double max_dev_measured;  // max |E - E0| of energies(s).total(), over the rotational energy
};

Oscillation stick_oscillation(double beta) {
  const test::SingleThread serial;
  const Material m = test::paper_material(/*mu=*/0.5, /*e=*/1.0, beta, /*eta=*/1.0);
  const double w0 = 300.0;  // rad/s: amplitude ~5e-4 rad, half the friction spring's sticking limit
  Spinner sp(m, w0, 1.0 / 40.0);
  const double rotational = 0.5 * sp.inertia * w0 * w0;
  const double e0 = energies(sp.s).total();
  Oscillation o{0.0, 0.0};
  double previous = sp.w(), first = -1.0, last = -1.0;
  int crossings = 0;
  for (int k = 0; k < 2500; ++k) {  // ~10 periods
    sp.s.advance();
    const double w = sp.w();
    if ((w < 0.0) != (previous < 0.0)) {
      const double t = sp.s.time - sp.s.dt * w / (w - previous);
      if (first < 0.0) first = t;
      last = t;
      ++crossings;
    }
    o.max_dev_measured = std::max(o.max_dev_measured, std::abs(energies(sp.s).total() - e0) / rotational);
    previous = w;
  }
  EXPECT_GT(crossings, 10);
  o.period = 2.0 * (last - first) / (crossings - 1);
  return o;
}

TEST(Rolling, StickingSpinOscillatesWithFrictionAndRollingStiffness) {
  const Material m = test::paper_material(0.5, 1.0, 0.12);
  const double mass = test::kDensity * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
  const double inertia = 0.4 * mass * kR * kR;
  const double a = 0.5 * (2.0 * kR - kDelta), re = 0.5 * kR;
  for (const double beta : {0.0, 0.12}) {
    const double stiffness = 2.0 * m.kt * (a * a + beta * kR * re);
    const double period = 2.0 * std::numbers::pi * std::sqrt(inertia / stiffness);
    const Oscillation o = stick_oscillation(beta);
    // Tolerance 0.5% (Verlet's period error at 250 steps per period is ~1e-4).
    EXPECT_NEAR(o.period, period, 5e-3 * period) << "beta = " << beta;
    std::printf("beta %.2f: period %.5e s (expected %.5e)\n", beta, o.period, period);
  }
}

// Everything sticks and nothing is damped, so the total energy must be conserved, to the
// integrator's bounded error (~1e-4 of the rotational energy here; tolerance 1e-3 of it).
// The own-radius torques of Eq. 9 do work R (w_i - w_j) x n . F_r = (R / R_e) F_r . v_r, twice
// the rolling spring's power for equal grains, so energies() must count (R / R_e) 1/2 beta kt
// xi_r^2: counted as a plain spring, the total dipped by ~2.8% of the rotational energy at each
// turning point and rose back.
TEST(Rolling, StickingRollingSpringEnergyIsConserved) {
  const Oscillation plain = stick_oscillation(0.0);
  EXPECT_LT(plain.max_dev_measured, 1e-3);
  const Oscillation o = stick_oscillation(0.12);
  EXPECT_LT(o.max_dev_measured, 1e-3);
  std::printf("energy deviation over the rotational energy: beta 0 %.2e; beta 0.12 %.2e\n",
              plain.max_dev_measured, o.max_dev_measured);
}

}  // namespace
}  // namespace quicksand
