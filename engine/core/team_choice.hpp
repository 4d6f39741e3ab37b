// Whether a simulation's steps run on the team of threads or on one thread, chosen by the machine's
// load and by timing both now and then. The results are the same bits either way; the speed is
// not: a team whose threads spin at barriers on cores that other processes keep busy runs several
// times slower than one thread (docs/benchmarks.md, "Threads for small samples": two 2-thread
// runs at once on 2 cores, 6.6 x slower each).
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "engine/core/simulation.hpp"

namespace quicksand {

// QUICKSAND_TEAM: unset, empty or "auto": TeamChoice chooses; "always": the team on every step
// that threads at all (a container whose /proc counts the host's tasks, or a benchmark). Any other
// value is std::invalid_argument naming the variable and the values it takes.
bool team_always();

// Tasks the kernel has runnable now that are not this process's threads (Linux: /proc/loadavg's
// "running/total" less this process's threads in state R); 0 where /proc cannot say.
int other_runnable_tasks();

class TeamChoice {
 public:
  // `other_tasks` tells the other processes' runnable tasks (tests give their own).
  explicit TeamChoice(std::function<int()> other_tasks = other_runnable_tasks)
      : always_(team_always()), other_tasks_(std::move(other_tasks)) {}

  using Clock = std::chrono::steady_clock;
  static constexpr std::int64_t kLooks = 8;        // looks at the machine's load, one a step
  static constexpr std::int64_t kProbeSteps = 64;  // timed steps each way
  static constexpr std::chrono::seconds kLookEvery{1}, kTimingLasts{30};

  // One step of `s` (Simulation::advance), on the team or on one thread as last chosen. It starts on
  // one thread and looks at the machine over kLooks steps, and again every kLookEvery: if other
  // processes' runnable tasks (their median, from /proc) and the team do not fit in the cores it
  // runs on one thread, without starting the team (whose idle threads spin on after a parallel
  // region, taking the cores the others need). With the cores free it keeps the faster way, timed
  // at the first such look and again kTimingLasts later: kProbeSteps on the team, then kProbeSteps
  // on one thread (steps that relist not counted), the smaller mean step time (the mean, because
  // on busy cores a team's step now and then waits out a scheduler slice for a thread). A
  // simulation that would run on one thread anyway (one thread available, or fewer grains than
  // its threaded_from) is left alone; under QUICKSAND_TEAM=always every other step is on the team.
  StepReport advance(Simulation& s);
  // Steps this chooser advanced on the team, and in all.
  std::int64_t team_steps() const { return team_steps_; }
  std::int64_t steps() const { return steps_; }

 private:
  enum class Phase { look, time_team, time_one, chosen };
  void look(Simulation& s);
  StepReport timed_step(Simulation& s);
  void choose();

  bool always_;
  std::function<int()> other_tasks_;
  Phase phase_ = Phase::look;
  std::size_t threaded_from_ = 0;  // the simulation's own, set back when the team is chosen
  bool started_ = false;
  Clock::time_point next_look_, timed_until_;
  std::optional<bool> team_faster_;  // the last timing's answer, while the cores stay free
  std::array<std::vector<double>, 2> seconds_;  // per timed step: [0] the team, [1] one thread
  std::vector<int> others_;                     // other processes' runnable tasks, one per look
  std::int64_t relisted_ = 0;                   // relisting steps left out of this way's timing
  std::int64_t team_steps_ = 0, steps_ = 0;
};

}  // namespace quicksand
