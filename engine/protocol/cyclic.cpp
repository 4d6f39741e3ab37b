#include "engine/protocol/cyclic.hpp"

#include <algorithm>
#include <cmath>

#include "engine/core/format.hpp"
#include "engine/core/measure.hpp"

namespace quicksand {

std::optional<CycleEnd> CycleWatch::check(const Simulation& s) {
  const double n = s.box.cycle->cycles(s.step, s.dt);
  const auto cycle = static_cast<std::int64_t>(std::floor(n));
  const double eps_z = axial_strain(s.box);
  // At the first check of a new cycle the last one's range is the one to report if the cycles are done.
  const double finished_range = progress_.strain_high - progress_.strain_low;
  const bool new_cycle = cycle != progress_.cycle;
  if (new_cycle) progress_ = {cycle, eps_z, eps_z};
  progress_.strain_low = std::min(progress_.strain_low, eps_z);
  progress_.strain_high = std::max(progress_.strain_high, eps_z);
  const std::string in = "in cycle " + std::to_string(cycle + 1) + " (after " + digits(n, 4) + " cycles)";
  const double p_eff = invariants(contact_stress(s, true)).p;
  if (p_eff < stop_.p_eff_below) {
    criterion_ = "p_eff";
    return CycleEnd{true, "liquefied " + in + ": p' = " + digits(p_eff) + " Pa, below " +
                              digits(stop_.p_eff_below) + " Pa (shear.liquefied_below of sigma'_c)"};
  }
  const double range = progress_.strain_high - progress_.strain_low;
  if (stop_.double_amplitude > 0.0 && range >= stop_.double_amplitude) {
    criterion_ = "double_amplitude";
    return CycleEnd{true, "liquefied " + in + ": eps_z ranged over " + digits(range) +
                              " within the cycle (shear.double_amplitude = " + digits(stop_.double_amplitude) + ")"};
  }
  if (n >= stop_.cycles)
    return CycleEnd{false, "completed " + digits(stop_.cycles) + " cycles without liquefying (p' = " +
                               digits(p_eff) + " Pa; eps_z ranged over " + digits(new_cycle ? finished_range : range) +
                               " in the last)"};
  return std::nullopt;
}

nlohmann::json CycleWatch::describe(const Simulation& s) const {
  const double n = s.box.cycle->cycles(s.step, s.dt);
  nlohmann::json out = {{"cycles", n}, {"liquefied", !criterion_.empty()}, {"criterion", criterion_},
                        {"frequency", s.box.cycle->frequency},
                        {"control", s.box.cycle->control == AxialCycle::Control::stress ? "stress" : "strain"},
                        {"amplitude", s.box.cycle->amplitude}, {"mean", s.box.cycle->mean},
                        {"last_cycle_strain_range", progress_.strain_high - progress_.strain_low}};
  out["cycles_to_liquefaction"] = criterion_.empty() ? nlohmann::json() : nlohmann::json(n);
  return out;
}

}  // namespace quicksand
