// A force term beyond contacts and walls (the pore-water constraint is one): it adds its forces to
// the grains each step, and to the walls, whose contact forces are in by then (the servo reads the
// walls' elastic force after the force terms), and declares its stiffness so the stable time step can
// account for it.
#pragma once

#include <span>

#include "engine/core/grains.hpp"
#include "engine/core/walls.hpp"

namespace quicksand {

class ForceTerm {
 public:
  virtual ~ForceTerm() = default;
  virtual const char* name() const = 0;
  // Adds to force[grain] and to the walls' force (and to their elastic_force, for a static push
  // the servo must balance); reads the walls' positions. Threaded from threaded_from grains on.
  // `dt` (s): the time since the last evaluation, over which a term with a state of its own (the
  // draining pore water) advances it; 0 when the same state is evaluated again.
  virtual void add_forces(const Grains& g, Box& box, std::span<Vec3> force, std::size_t threaded_from,
                          double dt) = 0;
  // Largest stiffness seen by one grain over that grain's mass, 1/s^2.
  virtual double max_stiffness_over_mass(const Grains& g) const = 0;
  virtual double energy() const = 0;  // J, stored by the term
};

}  // namespace quicksand
