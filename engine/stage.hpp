// A force stage beyond contacts and walls (the pore-water constraint is one): it adds its forces to
// the grains each step, and declares its stiffness so the stable time step can account for it.
#pragma once

#include <span>

#include "engine/grains.hpp"

namespace quicksand {

class ForceStage {
 public:
  virtual ~ForceStage() = default;
  virtual const char* name() const = 0;
  virtual void add_forces(const Grains& g, std::span<Vec3> force) = 0;
  // Largest stiffness seen by one grain over that grain's mass, 1/s^2.
  virtual double max_stiffness_over_mass(const Grains& g) const = 0;
  virtual double energy() const = 0;  // J, stored by the stage
};

}  // namespace quicksand
