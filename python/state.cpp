#include "python/state.hpp"

#include <stdexcept>

namespace quicksand::python {

Simulation& State::get() const {
  if (!sim_)
    throw std::runtime_error("this Simulation was lent to a run's callback, and the call has "
                             "returned: copy what you need (arrays, measures) inside the callback");
  return *sim_;
}

const Rng& State::rng() const {
  if (!owned_)
    throw std::runtime_error("a Simulation lent to a callback has no random-number state of its "
                             "own: the run writes its own checkpoints ([output] checkpoint_interval)");
  return rng_;
}

}  // namespace quicksand::python
