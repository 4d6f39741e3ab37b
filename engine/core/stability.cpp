#include "engine/core/stability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace quicksand {

StableStep stable_step(const Grains& g, const Material& m, double extra_omega2) {
  double worst = 0.0;  // largest omega^2 over the grains
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.fixed(i)) continue;
    const double r2_over_i = g.radius[i] * g.radius[i] * g.inv_inertia[i];
    const double per_spring = std::max({m.kn * g.inv_mass[i],
                                        m.kt * (g.inv_mass[i] + r2_over_i),
                                        m.rolling_stiffness * m.kt * r2_over_i});
    worst = std::max(worst, kCoordination * per_spring);
  }
  StableStep s;
  s.omega2_contacts = worst;
  s.omega2_force_terms = extra_omega2;
  // Stiffnesses acting on one grain add: the pore springs come on top of the contact springs.
  const double omega2 = worst + extra_omega2;
  s.dt_crit = omega2 > 0.0 ? 2.0 / std::sqrt(omega2) : std::numeric_limits<double>::infinity();
  return s;
}

}  // namespace quicksand
