// Every contact of a state as a flat record, grain-grain and wall contacts alike: what the contacts
// file of a snapshot holds (docs/run_directory.md), and enough to recompute the measures of
// docs/physics.md section 4 (the Christoffersen stress is sum f b / V over the records).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/core/simulation.hpp"

namespace quicksand {

struct ContactRecord {
  Vec3 contact_point;     // m
  Vec3 branch;            // x_j - x_i; for a wall contact, grain centre to contact point, m
  // Forces i exerts on j (for a wall contact, the grain on the wall), N:
  Vec3 normal_force;      // elastic, kn delta n
  Vec3 tangential_force;  // friction, kt xi (zero on the frictionless walls)
  Vec3 viscous_force;     // normal dashpot at the state's velocities, kept apart from the above
  double overlap = 0.0;   // m
  bool sliding = false;   // friction at the Coulomb cap mu |F_n| (never for a wall contact)
  int wall = -1;          // the wall's index 0-5, or -1 between two grains
  std::int32_t i = 0, j = -1;      // local grain indices (j = -1 for a wall contact)
  std::int64_t id_i = 0, id_j = -1;  // global grain ids (id_j = -1 for a wall contact)
};

// Grain-grain contacts in pair order, then the wall contacts by grain and wall.
std::vector<ContactRecord> contact_records(const Simulation& s);

}  // namespace quicksand
