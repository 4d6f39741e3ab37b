// The run is bitwise the same for any number of threads (contacts.cpp sums every grain's forces in
// one canonical order; reductions use fixed blocks): docs/physics.md section 2's reproducibility.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "engine/core/measure.hpp"
#include "engine/core/simulation.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

struct State {
  std::vector<std::int64_t> id;
  std::vector<Vec3> position, velocity, angular_velocity, force, torque;
  double wall_position, wall_speed, wall_work, kinetic;
  int relists;
};

// The dense packing with random velocities and spins (enough to relist the contacts), friction,
// damping and rolling resistance, the z_max wall servo-controlled at 5 kPa; 1000 steps.
State run(int threads) {
  omp_set_num_threads(threads);
  int team = 0;
#pragma omp parallel
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  EXPECT_EQ(team, threads);  // the team really has that many threads
  Simulation s;
  s.threaded_from = 0;  // 2000 grains are below the default size where a team starts: thread all
  test::load_packing(s, test::paper_material(/*mu=*/0.2, /*e=*/0.2, /*beta=*/0.12), 0.3);
  Wall& top = s.box.walls[kZMax];
  top.control = WallControl::servo;
  top.target_stress = 5.0e3;
  s.box.servo.max_speed = 1e-4 * test::min_radius(s.grains) / s.dt;
  s.prepare();
  test::randomise_velocities(s.grains, 0.3, 0.3 / 0.6e-3, 4242);
  s.refresh_forces();
  State st{};
  for (int k = 0; k < 1000; ++k)
    if (s.advance().relisted) ++st.relists;
  st.id = s.grains.id;
  st.position = s.grains.position;
  st.velocity = s.grains.velocity;
  st.angular_velocity = s.grains.angular_velocity;
  st.force = s.grains.force;
  st.torque = s.grains.torque;
  st.wall_position = top.position;
  st.wall_speed = top.inward_speed;
  st.wall_work = s.wall_work;
  st.kinetic = energies(s).kinetic;
  return st;
}

bool bitwise_equal(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

TEST(Threads, RunIsBitwiseIndependentOfThreadCount) {
  const int saved = omp_get_max_threads();
  const State one = run(1);
  for (const int threads : {2, 3}) {
    const State many = run(threads);
    EXPECT_EQ(many.id, one.id);
    EXPECT_TRUE(bitwise_equal(many.position, one.position)) << threads << " threads";
    EXPECT_TRUE(bitwise_equal(many.velocity, one.velocity)) << threads << " threads";
    EXPECT_TRUE(bitwise_equal(many.angular_velocity, one.angular_velocity)) << threads << " threads";
    EXPECT_TRUE(bitwise_equal(many.force, one.force)) << threads << " threads";
    EXPECT_TRUE(bitwise_equal(many.torque, one.torque)) << threads << " threads";
    EXPECT_EQ(std::memcmp(&many.wall_position, &one.wall_position, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&many.wall_speed, &one.wall_speed, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&many.wall_work, &one.wall_work, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&many.kinetic, &one.kinetic, sizeof(double)), 0);
    EXPECT_EQ(many.relists, one.relists);
  }
  omp_set_num_threads(saved);
  // The scene did exercise what it should: contacts relisted, the servo wall moved.
  EXPECT_GT(one.relists, 0);
  EXPECT_NE(one.wall_speed, 0.0);
  std::printf("1000 steps, %d relists, servo wall speed %.3e m/s\n", one.relists, one.wall_speed);
}

}  // namespace
}  // namespace quicksand
