// TeamChoice (engine/core/team_choice.hpp): a run's steps on the team of threads or on one, chosen
// by the machine's load and by timing. It keeps the bits, and stays off the team while another
// process keeps the cores busy (where a team's spinning threads would run several times slower).
#include <gtest/gtest.h>
#include <omp.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/simulation.hpp"
#include "engine/core/team_choice.hpp"
#include "engine_test_support.hpp"
#include "exception_message.hpp"

namespace quicksand {
namespace {

constexpr int kSteps = 400;  // the first look (8 steps) and both timings (64 + 64) and more

Simulation agitated_packing() {
  Simulation s;
  test::load_packing(s, test::paper_material(/*mu=*/0.2, /*e=*/0.2, /*beta=*/0.12), 0.3);
  s.prepare();
  test::randomise_velocities(s.grains, 0.3, 0.3 / 0.6e-3, 4242);
  s.refresh_forces();
  return s;
}

// Sets the team to every core (at least 2) for the scope.
class WholeTeam {
 public:
  WholeTeam() : saved_(omp_get_max_threads()) { omp_set_num_threads(std::max(2, omp_get_num_procs())); }
  ~WholeTeam() { omp_set_num_threads(saved_); }

 private:
  int saved_;
};

// A child process spinning on one core until the scope ends.
class BusyCore {
 public:
  BusyCore() : pid_(fork()) {
    if (pid_ == 0) {
      const auto end = std::chrono::steady_clock::now() + std::chrono::minutes(2);  // never outlives a test
      while (std::chrono::steady_clock::now() < end) {
      }
      _exit(0);
    }
  }
  ~BusyCore() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  bool started() const { return pid_ > 0; }

 private:
  pid_t pid_;
};

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

TEST(TeamChoice, KeepsTheBitsOfOneThread) {
  Simulation serial = agitated_packing();
  {
    const test::SingleThread one;
    for (int k = 0; k < kSteps; ++k) serial.advance();
  }
  const WholeTeam team;
  Simulation chosen = agitated_packing();
  TeamChoice choice;
  for (int k = 0; k < kSteps; ++k) choice.advance(chosen);
  EXPECT_TRUE(same_bits(chosen.grains.position, serial.grains.position));
  EXPECT_TRUE(same_bits(chosen.grains.velocity, serial.grains.velocity));
  EXPECT_TRUE(same_bits(chosen.grains.force, serial.grains.force));
  EXPECT_EQ(choice.steps(), kSteps);
  EXPECT_LE(choice.team_steps(), kSteps);
  std::printf("%lld of %d steps on the team of %d\n", static_cast<long long>(choice.team_steps()), kSteps,
              omp_get_max_threads());
}

TEST(TeamChoice, NoTeamOnOneThreadOrASmallSample) {
  {
    const test::SingleThread one;
    Simulation s = agitated_packing();
    TeamChoice choice;
    for (int k = 0; k < kSteps; ++k) choice.advance(s);
    EXPECT_EQ(choice.team_steps(), 0);
  }
  const WholeTeam team;
  Simulation s = agitated_packing();
  s.threaded_from = s.grains.size();  // the sample is below its threshold
  TeamChoice choice;
  for (int k = 0; k < kSteps; ++k) choice.advance(s);
  EXPECT_EQ(choice.team_steps(), 0);
  EXPECT_EQ(s.threaded_from, s.grains.size());  // left as it was
}

// Another process busy on one core: the team (every core) does not fit, so no step runs on it.
// On Linux the load comes from /proc, which this test needs.
TEST(TeamChoice, StaysOnOneThreadWhileAnotherProcessIsBusy) {
  ASSERT_TRUE(std::filesystem::exists("/proc/loadavg")) << "TeamChoice reads the load from /proc";
  const WholeTeam team;
  const BusyCore busy;
  ASSERT_TRUE(busy.started());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the child is running
  Simulation s = agitated_packing();
  TeamChoice choice;
  for (int k = 0; k < kSteps; ++k) choice.advance(s);
  EXPECT_EQ(choice.team_steps(), 0);
}

// A sample that relists on every step (a skin of 1e-12 m) still ends its timing: at least the
// first looks and kProbeSteps steps run on one thread (stuck timing the team, 392 of 400 did not).
// The machine is told to be idle, so that the timing happens whatever else runs.
TEST(TeamChoice, TimingEndsWhenEveryStepRelists) {
  const WholeTeam team;
  Simulation s = agitated_packing();
  s.skin = 1e-12;
  s.relist();
  TeamChoice choice([] { return 0; });
  for (int k = 0; k < kSteps; ++k) choice.advance(s);
  EXPECT_LE(choice.team_steps(), kSteps - TeamChoice::kLooks - TeamChoice::kProbeSteps);
}

// QUICKSAND_TEAM=always: every step on the team, busy machine or not; a bad value is refused
// naming the variable.
TEST(TeamChoice, EnvironmentAsksForTheTeamAlways) {
  const char* saved = std::getenv("QUICKSAND_TEAM");
  const std::string before = saved ? saved : "";
  const WholeTeam team;
  setenv("QUICKSAND_TEAM", "always", 1);
  {
    const BusyCore busy;
    Simulation s = agitated_packing();
    TeamChoice choice;
    for (int k = 0; k < kSteps; ++k) choice.advance(s);
    EXPECT_EQ(choice.team_steps(), kSteps);
  }
  setenv("QUICKSAND_TEAM", "sometimes", 1);
  const std::string message = test::message_of<std::invalid_argument>([] { TeamChoice choice; });
  EXPECT_NE(message.find("QUICKSAND_TEAM=sometimes"), std::string::npos) << message;
  EXPECT_NE(message.find("always"), std::string::npos) << message;
  if (saved) setenv("QUICKSAND_TEAM", before.c_str(), 1); else unsetenv("QUICKSAND_TEAM");
}

}  // namespace
}  // namespace quicksand
