// A simulation as Python holds it: owned by its Python object (made from a scene or a checkpoint),
// or lent by a run to its callback for the length of one call, after which every access is refused
// (the run goes on with the state; a kept reference must not reach it).
#pragma once

#include <memory>
#include <string>

#include "engine/core/random.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/team_choice.hpp"

namespace quicksand::python {

class State {
 public:
  State(std::unique_ptr<Simulation> owned, Rng rng) : owned_(std::move(owned)), sim_(owned_.get()), rng_(rng) {}
  explicit State(Simulation& lent) : sim_(&lent) {}

  // The simulation; std::runtime_error once a loan has ended.
  Simulation& get() const;
  bool owned() const { return owned_ != nullptr; }
  void end_loan() { sim_ = nullptr; }
  // The scene's random-number state (a checkpoint stores it); only an owned state has its own.
  const Rng& rng() const;
  // An owned simulation's choice of the team of threads or one for its steps.
  TeamChoice& team() { return team_; }

 private:
  std::unique_ptr<Simulation> owned_;
  Simulation* sim_;
  Rng rng_;
  TeamChoice team_;
};

// Lends `s` to Python for the scope of this object (a run's callback).
class Loan {
 public:
  explicit Loan(Simulation& s) : state_(std::make_shared<State>(s)) {}
  ~Loan() { state_->end_loan(); }
  Loan(const Loan&) = delete;
  Loan& operator=(const Loan&) = delete;
  const std::shared_ptr<State>& state() const { return state_; }

 private:
  std::shared_ptr<State> state_;
};

}  // namespace quicksand::python
