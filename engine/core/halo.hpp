// What a step needs of a domain decomposition (engine/parallel/domain.hpp): a Simulation holding
// one rank's share of a sample keeps its own grains and ghost copies of the other ranks' grains
// its own can touch, all in the global order of one process, so every grain it owns sums its
// pairs exactly as there. One process has no Halo (Simulation::halo is null).
#pragma once

#include <vector>

#include "engine/core/comm.hpp"
#include "engine/core/reduce.hpp"

namespace quicksand {

class Simulation;

class Halo {
 public:
  virtual ~Halo() = default;
  // The grains this rank owns, [begin, end) of its arrays (the others are ghosts); the first one's
  // global index starts a reduction block.
  virtual GrainRange owned() const = 0;
  virtual const Comm& ranks() const = 0;
  // After the drift: the ghosts take their owners' positions and velocities; returns whether a
  // grain of any rank has left its neighbour-list reference (`stale`: one of this rank's own).
  // Called by one thread of a team.
  virtual bool exchange(Simulation& s, bool stale) = 0;
  // The ghosts anew (each rank's grains within reach of another's, from where they are now) and
  // the contacts listed on them, every spring kept.
  virtual void relist(Simulation& s) = 0;
  // A collective: the ghosts' entries of `values` (one a local grain, the own ones filled) take
  // their owners' (a measure that needs a ghost's own count, as the rattlers do).
  virtual void fill_ghosts(std::vector<int>& values) const = 0;
};

}  // namespace quicksand
