#include "engine/snapshot.hpp"

namespace quicksand {
namespace {

// The plain fields a simulation and its snapshot share, copied either way.
template <class To, class From>
void copy_plain_state(To& to, const From& from) {
  to.grains = from.grains;
  to.box = from.box;
  to.material = from.material;
  to.dt = from.dt;
  to.skin = from.skin;
  to.time = from.time;
  to.wall_work = from.wall_work;
  to.damping = from.damping;
  to.step = from.step;
}

}  // namespace

Snapshot capture(const Simulation& s, const std::string& rng_state) {
  Snapshot snap;
  copy_plain_state(snap, s);
  snap.springs = s.contacts().records(s.grains);
  snap.rng_state = rng_state;
  if (const PoreWaterTerm* pore = find_pore_water(s)) snap.pore_water = pore->record();
  return snap;
}

void restore(Simulation& s, const Snapshot& snap) {
  copy_plain_state(s, snap);
  s.relist();
  s.contacts().restore(s.grains, snap.springs);
}

void restore_with_pore_water(Simulation& s, const Snapshot& snap) {
  restore(s, snap);
  s.force_terms.clear();
  if (snap.pore_water) s.force_terms.push_back(std::make_unique<PoreWaterTerm>(*snap.pore_water, s.grains, s.box));
}

}  // namespace quicksand
