#include "engine/core/team_choice.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

namespace quicksand {
namespace {

// No sample is this large; the loops compare it with signed counts too.
constexpr std::size_t kNever = std::numeric_limits<std::int64_t>::max();

double mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

}  // namespace

int other_runnable_tasks() {
  std::ifstream loadavg("/proc/loadavg");
  double load1, load5, load15;
  std::string tasks;
  if (!(loadavg >> load1 >> load5 >> load15 >> tasks)) return 0;
  const int running = std::atoi(tasks.c_str());
  int ours = 0;
  std::error_code error;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", error)) {
    std::ifstream stat(task.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const std::size_t name_end = line.rfind(')');  // "tid (name) S ...": the name may hold spaces
    if (name_end != std::string::npos && name_end + 2 < line.size() && line[name_end + 2] == 'R') ++ours;
  }
  return std::max(0, running - ours);
}

bool team_always() {
  const char* asked = std::getenv("QUICKSAND_TEAM");
  if (!asked || !*asked || std::strcmp(asked, "auto") == 0) return false;
  if (std::strcmp(asked, "always") == 0) return true;
  throw std::invalid_argument("QUICKSAND_TEAM=" + std::string(asked) + ": expected auto (the default) or always");
}

StepReport TeamChoice::advance(Simulation& s) {
  if (!started_) {
    threaded_from_ = s.threaded_from;
    s.threaded_from = kNever;  // one thread until the machine is seen to have the cores
    started_ = true;
  }
  ++steps_;
  const bool threads = omp_get_max_threads() > 1 && s.grains.size() > threaded_from_;
  if (always_ || !threads) {
    s.threaded_from = threaded_from_;
    team_steps_ += threads;
    return s.advance();
  }
  switch (phase_) {
    case Phase::chosen:
      if (Clock::now() >= next_look_) phase_ = Phase::look;
      break;
    case Phase::look:
      others_.push_back(other_tasks_());
      if (static_cast<std::int64_t>(others_.size()) == kLooks) look(s);
      break;
    case Phase::time_team:
    case Phase::time_one:
      return timed_step(s);
  }
  team_steps_ += s.threaded_from == threaded_from_;
  return s.advance();
}

void TeamChoice::look(Simulation& s) {
  std::nth_element(others_.begin(), others_.begin() + others_.size() / 2, others_.end());
  const bool free_cores = others_[others_.size() / 2] + omp_get_max_threads() <= omp_get_num_procs();
  others_.clear();
  if (!free_cores) {
    s.threaded_from = kNever;
    team_faster_.reset();  // time again once the cores are free: the load may have changed
    choose();
  } else if (!team_faster_ || Clock::now() >= timed_until_) {
    phase_ = Phase::time_team;
  } else {
    s.threaded_from = *team_faster_ ? threaded_from_ : kNever;
    choose();
  }
}

StepReport TeamChoice::timed_step(Simulation& s) {
  const int way = phase_ == Phase::time_team ? 0 : 1;
  s.threaded_from = way == 0 ? threaded_from_ : kNever;
  team_steps_ += way == 0;
  const auto start = Clock::now();
  const StepReport report = s.advance();
  // A relisting step costs several others: it would weigh on the way it fell in (unless nearly every
  // step relists, which would keep the timing from ending).
  if (!report.relisted || ++relisted_ > kProbeSteps)
    seconds_[way].push_back(std::chrono::duration<double>(Clock::now() - start).count());
  if (static_cast<std::int64_t>(seconds_[way].size()) == kProbeSteps) {
    relisted_ = 0;
    if (way == 0) {
      phase_ = Phase::time_one;
    } else {
      team_faster_ = mean(seconds_[0]) < mean(seconds_[1]);
      timed_until_ = Clock::now() + kTimingLasts;
      s.threaded_from = *team_faster_ ? threaded_from_ : kNever;
      seconds_[0].clear();
      seconds_[1].clear();
      choose();
    }
  }
  return report;
}

void TeamChoice::choose() {
  phase_ = Phase::chosen;
  next_look_ = Clock::now() + kLookEvery;
}

}  // namespace quicksand
