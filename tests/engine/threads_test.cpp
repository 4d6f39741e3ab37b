// The run is bitwise the same for any number of threads (contacts.cpp sums every grain's forces in
// one canonical order; reductions use fixed blocks) and at every instruction-set level of the contact
// kernel (kernel_level.hpp: no fused multiply-add): docs/physics.md section 2's reproducibility.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <cstring>
#include <optional>
#include <set>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/kernel_level.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/team_region.hpp"
#include "engine_test_support.hpp"
#include "exception_message.hpp"

namespace quicksand {
namespace {

struct State {
  std::vector<std::int64_t> id;
  std::vector<Vec3> position, velocity, angular_velocity, force, torque;
  double wall_position, wall_speed, wall_work, kinetic;
  int relists;
};

// The step's paths: walls last (the half kick in the walls' pass), an affine stretch (the map's
// work summed where the grains are), pore water (a force term after the walls).
enum class Path { plain, affine, wet };

// The dense packing with random velocities and spins (enough to relist the contacts), friction,
// damping and rolling resistance (unless `rolling` is false), the z_max wall servo-controlled at
// 5 kPa (`Path::affine`: every wall, the box stretched, a background damping); 1000 steps, the
// contacts at `level` (default: the build's best).
State run(int threads, bool rolling = true, std::optional<KernelLevel> level = std::nullopt,
          Path path = Path::plain) {
  omp_set_num_threads(threads);
  int team = 0;
#pragma omp parallel
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  EXPECT_EQ(team, threads);  // the team really has that many threads
  Simulation s;
  if (level) s.contacts().use_kernel_level(*level);
  s.threaded_from = 0;  // 2000 grains are below the default size where a team starts: thread all
  test::load_packing(s, test::paper_material(/*mu=*/0.2, /*e=*/0.2, /*beta=*/rolling ? 0.12 : 0.0), 0.3);
  Wall& top = s.box.walls[kZMax];
  for (Wall& wall : s.box.walls) {
    if (path != Path::affine && &wall != &top) continue;
    wall.control = WallControl::servo;
    wall.target_stress = 6.0e3;
  }
  top.target_stress = 5.0e3;
  s.box.servo.max_speed = 1e-4 * test::min_radius(s.grains) / s.dt;
  if (path == Path::affine) {
    s.box.affine = true;
    s.damping = 200.0;
  }
  s.prepare();
  if (path == Path::wet) s.force_terms.push_back(PoreWaterTerm::build({1e7, 33, 1}, s.grains, s.box, nullptr));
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

void expect_same_bits(const State& a, const State& b, const std::string& what) {
  EXPECT_EQ(a.id, b.id) << what;
  EXPECT_TRUE(bitwise_equal(a.position, b.position)) << what;
  EXPECT_TRUE(bitwise_equal(a.velocity, b.velocity)) << what;
  EXPECT_TRUE(bitwise_equal(a.angular_velocity, b.angular_velocity)) << what;
  EXPECT_TRUE(bitwise_equal(a.force, b.force)) << what;
  EXPECT_TRUE(bitwise_equal(a.torque, b.torque)) << what;
  EXPECT_EQ(std::memcmp(&a.wall_position, &b.wall_position, sizeof(double)), 0) << what;
  EXPECT_EQ(std::memcmp(&a.wall_speed, &b.wall_speed, sizeof(double)), 0) << what;
  EXPECT_EQ(std::memcmp(&a.wall_work, &b.wall_work, sizeof(double)), 0) << what;
  EXPECT_EQ(std::memcmp(&a.kinetic, &b.kinetic, sizeof(double)), 0) << what;
  EXPECT_EQ(a.relists, b.relists) << what;
}

TEST(Threads, RunIsBitwiseIndependentOfThreadCount) {
  const int saved = omp_get_max_threads();
  for (const Path path : {Path::plain, Path::affine, Path::wet}) {
    const std::string name = path == Path::plain ? "plain" : path == Path::affine ? "affine" : "wet";
    const State one = run(1, true, std::nullopt, path);
    for (const int threads : {2, 3, 5})
      expect_same_bits(run(threads, true, std::nullopt, path), one, name + ", " + std::to_string(threads) + " threads");
    // The scene did exercise what it should: contacts relisted, the servo wall moved.
    EXPECT_GT(one.relists, 0) << name;
    EXPECT_NE(one.wall_speed, 0.0) << name;
    std::printf("%s: 1000 steps, %d relists, servo wall speed %.3e m/s\n", name.c_str(), one.relists, one.wall_speed);
  }
  omp_set_num_threads(saved);
}

// The step's passes run in team_region: on the allowed team where threaded, else once on this
// thread, where its barriers and worksharing loops still work (one thread takes every iteration).
TEST(Threads, TeamRegionHasTheTeamOnlyWhereThreaded) {
  const int saved = omp_get_max_threads();
  const auto threads_seen = [](bool threaded, int allowed) {
    omp_set_num_threads(allowed);
    std::set<int> seen;
    int calls = 0, iterations = 0, singles = 0;
    team_region(threaded, [&] {
#pragma omp critical
      {
        seen.insert(omp_get_thread_num());
        ++calls;
      }
#pragma omp barrier
#pragma omp for
      for (int i = 0; i < 100; ++i) {
#pragma omp atomic
        ++iterations;
      }
#pragma omp single
      ++singles;
    });
    const std::string what = "threaded " + std::to_string(threaded) + ", " + std::to_string(allowed) + " allowed";
    EXPECT_EQ(iterations, 100) << what;
    EXPECT_EQ(singles, 1) << what;
    EXPECT_EQ(calls, static_cast<int>(seen.size())) << what;
    return static_cast<int>(seen.size());
  };
  EXPECT_EQ(threads_seen(true, 3), 3);
  EXPECT_EQ(threads_seen(false, 3), 1);
  EXPECT_EQ(threads_seen(true, 1), 1);  // (one thread allowed: the same either way, here for the loop)
  omp_set_num_threads(saved);
}

// Every level this build has and this CPU runs gives the bits of the lowest, with rolling resistance
// and without (two contact kernels), and under the affine stretch (the sample-response kernel).
// Fused multiply-add in the x86-64-v3/v4 code (no -ffp-contract=off) fails this test.
TEST(KernelLevels, RunIsBitwiseIndependentOfKernelLevel) {
  const std::vector<KernelLevel> levels = runnable_kernel_levels();
  if (levels.size() < 2)
    GTEST_SKIP() << "this build or CPU has one kernel level only (" << name(levels.front()) << ")";
  struct Case {
    bool rolling;
    Path path;
    const char* name;
  };
  for (const Case c : {Case{true, Path::plain, ", rolling"}, Case{false, Path::plain, ", no rolling"},
                       Case{true, Path::affine, ", affine"}}) {
    const State lowest = run(1, c.rolling, levels.front(), c.path);
    for (std::size_t k = 1; k < levels.size(); ++k)
      expect_same_bits(run(1, c.rolling, levels[k], c.path), lowest, std::string(name(levels[k])) + c.name);
  }
}

TEST(KernelLevels, EnvironmentChoosesTheLevel) {
  const std::vector<KernelLevel> levels = runnable_kernel_levels();
  ASSERT_FALSE(levels.empty());
  const char* saved = std::getenv("QUICKSAND_KERNEL");
  const std::string before = saved ? saved : "";
  unsetenv("QUICKSAND_KERNEL");
  EXPECT_EQ(default_kernel_level(), levels.back());  // the best
  setenv("QUICKSAND_KERNEL", std::string(name(levels.front())).c_str(), 1);
  EXPECT_EQ(default_kernel_level(), levels.front());
  EXPECT_EQ(Simulation().contacts().kernel_level(), levels.front());
  setenv("QUICKSAND_KERNEL", "x86-64-v9", 1);
  const std::string message = test::message_of<std::invalid_argument>([] { default_kernel_level(); });
  EXPECT_NE(message.find("QUICKSAND_KERNEL=x86-64-v9"), std::string::npos) << message;
  EXPECT_NE(message.find(std::string(name(levels.back()))), std::string::npos) << message;
  if (saved) setenv("QUICKSAND_KERNEL", before.c_str(), 1); else unsetenv("QUICKSAND_KERNEL");
}

}  // namespace
}  // namespace quicksand
