// The affine compression (Box::affine, docs/physics.md section 6): grain centres follow the box's
// stretch, the map's work enters the energy budget, the servo walls hold the sample's own stress
// with one strain for every axis and shift the box where an axis' walls differ, and the wall
// dashpot sees the motion relative to the stretch (the damping's switch: damping_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/core/measure.hpp"
#include "engine/core/sample_response.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {


void move_wall(Box& box, int w, double inward_speed) {
  box.walls[w].control = WallControl::velocity;
  box.walls[w].velocity = inward_speed;
  box.walls[w].inward_speed = inward_speed;
}

// Three grains far from each other and from the walls, at rest. The x walls close at the same
// speed: every centre keeps its place relative to the walls, x(t) - c = (x0 - c) L(t) / L0, to
// rounding (1e-12 relative over 1000 steps). The z walls move together one way: the box translates
// and does not stretch, and the map carries no translation, so z is unchanged. Without the map
// nothing moves at all.
TEST(Affine, FreeCentresFollowTheStretchNotTheTranslation) {
  Simulation s;
  s.material = test::paper_material(0.2, 0.2);
  const Vec3 x0[3] = {{0.002, 0.003, 0.004}, {0.007, 0.005, 0.002}, {0.004, 0.008, 0.007}};
  for (int k = 0; k < 3; ++k) s.grains.add(k, x0[k], 0.5e-3, test::kDensity);
  s.box = Box::around({0, 0, 0}, {0.01, 0.01, 0.01});
  s.dt = 1e-7;
  s.skin = 1e-4;
  s.box.affine = true;
  move_wall(s.box, 0, 0.5);
  move_wall(s.box, 1, 0.5);
  move_wall(s.box, 4, 0.3);   // z_min moves up
  move_wall(s.box, 5, -0.3);  // z_max moves up too
  s.prepare(false);
  for (int k = 0; k < 1000; ++k) s.advance();
  const double stretch = s.box.length(0) / 0.01;
  ASSERT_NEAR(stretch, 1.0 - 2 * 0.5 * 1e-4 / 0.01, 1e-12);
  ASSERT_NEAR(s.box.walls[kZMin].position, 0.3 * 1e-4, 1e-15);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.grains.position[k].x, 0.005 + (x0[k].x - 0.005) * stretch, 1e-12 * 0.01) << k;
    EXPECT_EQ(s.grains.position[k].y, x0[k].y) << k;
    EXPECT_NEAR(s.grains.position[k].z, x0[k].z, 1e-12 * 0.01) << k;
  }
}

// Energy: the frictionless elastic packing of tests/data (no dashpots, e = 1), agitated (kinetic
// energy about the elastic one) and squeezed affinely along x at a strain rate of 2 /s for 2000
// steps. Kinetic + elastic energy minus the work of the walls and of the map stays at its start
// value to 2e-4 of it (measured: 8.4e-5, with 18 E0 of work done). The map's work is not small
// here: the agitated grains are far from balance. Measured without it: 4.6e-2; with the forces
// before the move alone instead of the trapezoid: 3.0e-4.
TEST(Affine, TheMapsWorkClosesTheEnergyBudget) {
  const test::SingleThread serial;
  Simulation s;
  test::load_packing(s, test::paper_material(/*mu=*/0.0, /*e=*/1.0), 0.1);
  s.box.affine = true;
  s.prepare();
  const Energies at_rest = energies(s);
  double mass = 0.0;
  for (double im : s.grains.inv_mass) mass += 1.0 / im;
  test::randomise_velocities(s.grains, std::sqrt(2.0 * (at_rest.contact + at_rest.wall) / (3.0 * mass)),
                             0.0, 2026);
  s.refresh_forces();
  const double speed = 0.5 * 2.0 * s.box.length(0);  // each x wall: half the axis' rate x length
  move_wall(s.box, 0, speed);
  move_wall(s.box, 1, speed);
  const double e0 = energies(s).total();
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    s.advance();
    worst = std::max(worst, std::abs(energies(s).total() - e0 - s.wall_work) / e0);
  }
  std::printf("energy budget error %.2e of E0 (work done %.2e of E0)\n", worst, s.wall_work / e0);
  EXPECT_GT(s.wall_work, 0.05 * e0);  // the squeeze did work worth testing
  EXPECT_LT(worst, 2e-4);
}

// The sample servo keeps the box's shape: one grain, no contacts, servo walls of different targets
// on each axis (x 4 kPa, y 5 kPa, z 6 kPa) in a 10 x 12 x 10 mm box close every axis at one strain
// per step, capped where the longest axis' walls reach the speed cap (they move fastest): the
// box keeps its proportions.
TEST(Affine, OneStrainForEveryServoAxis) {
  Simulation s = test::one_grain({0.01, 0.012, 0.01});
  s.box.affine = true;
  s.box.servo.max_speed = 0.1;
  for (int w = 0; w < Box::kWalls; ++w) {
    s.box.walls[w].control = WallControl::servo;
    s.box.walls[w].target_stress = 4e3 + 1e3 * Box::axis(w);
  }
  s.prepare(false);
  for (int k = 0; k < 200; ++k) s.advance();
  EXPECT_NEAR(s.box.walls[kYMin].inward_speed, 0.1, 1e-12);
  EXPECT_NEAR(s.box.walls[kXMin].inward_speed, 0.1 * s.box.length(0) / s.box.length(1), 1e-12);
  EXPECT_NEAR(s.box.length(1) / s.box.length(0), 1.2, 1e-12);
  EXPECT_NEAR(s.box.length(2) / s.box.length(0), 1.0, 1e-12);
}

// The servo on the 5 kPa packing of tests/data (at rest in its walls), affine, its speed cap out of
// the way: asked for 4 kPa, every wall moves out and every axis strains alike (the mean is 20% off,
// outside the 5% band where axes correct themselves); asked for 6 kPa, in. One step of the walls
// then moves the sample's mean stress gain x the excess towards the target at the affine modulus:
// measured 0.485 (4 kPa) and 0.501 (6 kPa) of the excess for gain 0.5 (the contacts answer the map at once; the springs' Voigt
// modulus without the cross terms would give 0.8, a factor 2 off it 0.25 or 1).
TEST(Affine, ServoClosesGainTimesTheExcessPerStep) {
  const test::SingleThread serial;
  for (const double target : {4.0e3, 6.0e3}) {
    Simulation s;
    test::load_packing(s, test::paper_material(0.0, 0.2), 0.3);
    s.box.affine = true;
    s.box.servo.max_speed = 10.0;
    for (Wall& w : s.box.walls) {
      w.control = WallControl::servo;
      w.target_stress = target;
    }
    s.prepare();
    s.advance();  // sets the speeds from the state; the walls move at the next step
    const ServoAxes axes = s.box.servo_axes();
    const double before = axes.mean_excess(sample_response(s));
    // Each axis' strain rate (its walls' speeds summed over its length; a shift of the box, where
    // its two walls differ a little, cancels in the sum).
    auto rate = [&](int a) { return 2.0 * s.box.stretch_speed(a) / s.box.length(a); };
    for (int w = 0; w < Box::kWalls; ++w)
      EXPECT_EQ(s.box.walls[w].inward_speed > 0.0, target > 5.0e3) << "wall " << w << " at " << target;
    for (int a = 1; a < 3; ++a) EXPECT_NEAR(rate(a), rate(0), 1e-9 * std::abs(rate(0))) << "axis " << a;
    s.advance();
    const double closed = 1.0 - axes.mean_excess(sample_response(s)) / before;
    std::printf("target %.0f Pa: one step closed %.3f of the excess %.1f Pa\n", target, closed, before);
    EXPECT_GT(closed, 0.4);
    EXPECT_LT(closed, 0.6);
  }
}

// Stretches axis b of the state by 1 - eps about the box's centre, walls and free centres alike
// (what the map and the servo do to the sample over a step).
void stretch_axis(Simulation& s, int b, double eps) {
  const double c = 0.5 * (s.box.walls[2 * b].position + s.box.walls[2 * b + 1].position);
  for (Vec3& x : s.grains.position) x[b] = c + (x[b] - c) * (1.0 - eps);
  for (int w : {2 * b, 2 * b + 1}) s.box.walls[w].position = c + (s.box.walls[w].position - c) * (1.0 - eps);
}

// What the servo holds, against two independent computations on the 2000-grain packing at 5 kPa:
// sigma_aa is the whole-sample Christoffersen stress with the wall contacts (measure.cpp; 1e-12,
// the sums' order differs), and M_ab the central difference of sigma_aa under a stretch of axis b
// (eps = +-1e-7): the normal springs' term is its leading part, the rest (the branches' and the
// box's own shortening) is smaller by the overlap over the branch, about 1e-4, so the tolerance is
// 2e-3 of M_ab (measured: up to 6e-4). The walls carry a share of each M_aa (printed) that fails it if left out.
TEST(Affine, SampleResponseIsTheSampleStressAndItsStiffness) {
  test::SingleThread one;
  Simulation s;
  test::load_packing(s, test::paper_material(0.2, 0.2), 0.3);
  s.prepare();
  const SampleResponse r = sample_response(s);
  const Eigen::Matrix3d sigma = contact_stress(s, true);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(r.stress[a], sigma(a, a), 1e-12 * sigma(a, a)) << a;
    EXPECT_GT(r.stress[a], 4e3) << a;  // the packing's 5 kPa
  }
  const double eps = 1e-7;
  for (int b = 0; b < 3; ++b) {
    const std::vector<Vec3> positions = s.grains.position;
    const Box box = s.box;
    const auto stretched = [&](double e) {
      stretch_axis(s, b, e);
      const SampleResponse out = sample_response(s);
      s.grains.position = positions;
      s.box = box;
      return out;
    };
    const SampleResponse rp = stretched(eps), rm = stretched(-eps);
    for (int a = 0; a < 3; ++a) {
      const double measured = (rp.stress[a] - rm.stress[a]) / (2 * eps);
      EXPECT_NEAR(r.modulus[a][b], measured, 2e-3 * r.modulus[a][b]) << "M_" << a << b;
    }
  }
  for (int a = 0; a < 3; ++a) {
    double walls = 0.0;
    for (std::size_t i = 0; i < s.grains.size(); ++i)
      for (int w : {2 * a, 2 * a + 1}) {
        const double gap = s.box.gap(w, s.grains.position[i]);
        if (s.grains.radius[i] - gap > 0.0) walls += s.material.kn * gap * gap;
      }
    std::printf("M_%d%d = %.4e Pa, of which the walls %.2f%%\n", a, a, r.modulus[a][a],
                100.0 * walls / s.box.volume() / r.modulus[a][a]);
  }
}

// The box follows the sample: one grain pressed on x_max alone, the x walls servo-controlled to the
// sample's own stress (so no stretch is asked): both walls move the same way, +x, away from the
// pressed wall at the walls method's servo speed for half the difference, alpha A (sigma / 2) /
// (kn dt) with one contact; and never faster than 1% of the speed cap.
TEST(Affine, BoxShiftsWhereAnAxisWallsDiffer) {
  Simulation s = test::one_grain({0.0055 - 1e-7, 0.01, 0.01});
  s.dt = 1e-8;
  s.box.affine = true;
  s.box.servo.max_speed = 1000.0;  // the shift may take 1% of it: above the 2.5 m/s asked
  s.prepare(false);
  const double sigma = s.material.kn * 1e-7 / s.box.area(1);
  const double sample_xx = sample_response(s).stress[0];
  for (int w : {0, 1}) {
    s.box.walls[w].control = WallControl::servo;
    s.box.walls[w].target_stress = sample_xx;
  }
  const SampleResponse sample = sample_response(s);
  s.box.update_speeds(s.material.kn, s.dt, &sample);
  // Guard: the shift's formula (walls.cpp); its effect is checked at the end of the test.
  const double expected = s.box.servo.gain * s.box.area(1) / (s.material.kn * s.dt) * 0.5 * sigma;
  EXPECT_NEAR(s.box.walls[kXMin].inward_speed, expected, 1e-9 * expected);   // x_min moves in: +x
  EXPECT_NEAR(s.box.walls[kXMax].inward_speed, -expected, 1e-9 * expected);  // x_max moves out: +x
  s.box.servo.max_speed = 100.0;
  s.box.update_speeds(s.material.kn, s.dt, &sample);
  EXPECT_EQ(s.box.walls[kXMin].inward_speed, 1.0);
  EXPECT_EQ(s.box.walls[kXMax].inward_speed, -1.0);
  // What the shift does: in one step the pressed wall backs off by gain x half the difference, so
  // its elastic stress (the servo's measure; the dashpot pulls as the wall backs off at 2.5 m/s)
  // falls from sigma to sigma (1 - gain / 2). The grain moves 3e-5 of the overlap: tolerance 1e-3.
  s.box.servo.max_speed = 1000.0;
  s.box.update_speeds(s.material.kn, s.dt, &sample);
  s.advance();
  EXPECT_NEAR(s.box.walls[kXMax].elastic_force / s.box.area(kXMax), sigma * (1.0 - 0.5 * s.box.servo.gain),
              1e-3 * sigma);
}

// Under a symmetric stretch a grain at rest against a wall does not approach it: the stretch
// closes the gap as a growing radius would, unseen by the dashpot. Without the map it does, at the
// wall's speed; an extra motion of the grain counts either way.
TEST(Affine, WallDashpotSeesTheMotionRelativeToTheStretch) {
  Box box = Box::around({0, 0, 0}, {0.01, 0.01, 0.01});
  for (int w : {0, 1}) {
    box.walls[w].control = WallControl::velocity;
    box.walls[w].inward_speed = 0.2;
  }
  box.affine = true;
  EXPECT_EQ(box.approach_speed(1, {0, 0, 0}), 0.0);
  EXPECT_DOUBLE_EQ(box.approach_speed(1, {0.05, 0, 0}), 0.05);
  box.affine = false;
  EXPECT_DOUBLE_EQ(box.approach_speed(1, {0, 0, 0}), 0.2);
}

// Switching the stretch off adds its velocity to each free grain (0 at the box's centre, minus
// the stretch speed at the walls), so the wall dashpots see the motion they saw; on again removes it.
TEST(Affine, SwitchingTheStretchKeepsTheMotion) {
  Simulation s = test::one_grain({0.01, 0.01, 0.01}, {0.0095, 0.0075, 0.005});
  s.grains.velocity[0] = {0.01, -0.02, 0.03};
  s.box.walls[kXMin].inward_speed = 0.1;   // x: a stretch of 0.2 with a translation of 0.1
  s.box.walls[kXMax].inward_speed = 0.3;
  s.box.walls[kYMax].inward_speed = 0.4;   // y: 0.2, the low wall still
  s.box.affine = true;
  const double approach = s.box.approach_speed(1, s.grains.velocity[0]);
  s.set_affine(false);
  const Vec3 v = s.grains.velocity[0];
  EXPECT_DOUBLE_EQ(v[0], 0.01 - 0.2 * 0.9);   // (x - c) / (L / 2) = 0.9
  EXPECT_DOUBLE_EQ(v[1], -0.02 - 0.2 * 0.5);
  EXPECT_DOUBLE_EQ(v[2], 0.03);                // z still: no stretch
  // A grain at the wall itself would see the same approach; this one, 0.5 mm inside, flows inwards
  // at 0.9 of the stretch speed, so the wall closes on it faster by 0.1 of it.
  EXPECT_NEAR(s.box.approach_speed(1, v), approach + 0.02, 1e-15);
  s.set_affine(true);
  EXPECT_NEAR(s.grains.velocity[0][0], 0.01, 1e-15);
  EXPECT_NEAR(s.grains.velocity[0][1], -0.02, 1e-15);
  s.set_affine(true);  // no change of frame, no change
  EXPECT_NEAR(s.grains.velocity[0][0], 0.01, 1e-15);
}

}  // namespace
}  // namespace quicksand
