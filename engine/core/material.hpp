// Contact material (docs/physics.md section 1, Table I) and the constants derived from it once.
#pragma once

#include <cmath>
#include <numbers>

namespace quicksand {

struct Material {
  double kn = 1.0e6;              // N/m, normal pair stiffness
  double kt = 1.0e6;              // N/m, tangential stiffness
  double mu = 0.2;                // Coulomb friction coefficient between grains
  double restitution = 0.2;       // e in (0, 1]; 1 means no normal damping
  double rolling_stiffness = 0.0; // beta: rolling spring = beta * kt (0 switches rolling off)
  double rolling_friction = 1.0;  // eta: rolling force cap = eta * mu * |Fn|

  // gamma_n = 2 w0 |ln e| / sqrt(pi^2 + ln^2 e) with w0 = sqrt(kn/m_e) (Eq. 5 solved for gamma_n);
  // the dashpot m_e gamma_n then equals damping_factor() * sqrt(kn m_e).
  double damping_factor() const {
    if (restitution >= 1.0) return 0.0;
    const double l = std::log(restitution);
    return 2.0 * std::abs(l) / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
  }
  bool rolling() const { return rolling_stiffness > 0.0; }
};

// The normal dashpot m_e gamma_n (N s/m) of a contact whose effective mass has the inverse
// `inv_mass` (1/m_i + 1/m_j between grains, a grain's own against a wall): 0 where that is 0 (fixed
// grains); `factor` is Material::damping_factor().
inline double normal_dashpot(double factor, double kn, double inv_mass) {
  return inv_mass > 0.0 ? factor * std::sqrt(kn / inv_mass) : 0.0;
}

}  // namespace quicksand
