// The end of a cyclic shear (StopCondition::Kind::liquefaction, docs/physics.md section 5):
// liquefaction, by the effective mean stress or by the double amplitude of the axial strain within
// one cycle, or the cycles asked for done. Checked every check_interval steps; its progress goes
// into the checkpoint, so a restart stops where the uninterrupted run does.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "engine/core/saved_state.hpp"
#include "engine/core/simulation.hpp"
#include "engine/scene/scene.hpp"

namespace quicksand {

struct CycleEnd {
  bool liquefied = false;
  std::string message;  // what ended it, for the user
};

class CycleWatch {
 public:
  CycleWatch(const StopCondition& stop, const CycleProgress& progress) : stop_(stop), progress_(progress) {}
  // The state's check: its end, or nothing while the cycles go on.
  std::optional<CycleEnd> check(const Simulation& s);
  const CycleProgress& progress() const { return progress_; }
  // run.json's "cycles": how many (fractional, at the stop), and whether and by what it liquefied.
  nlohmann::json describe(const Simulation& s) const;

 private:
  StopCondition stop_;
  CycleProgress progress_;
  std::string criterion_;  // "p_eff" or "double_amplitude" once liquefied
};

}  // namespace quicksand
