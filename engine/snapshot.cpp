#include "engine/snapshot.hpp"

namespace quicksand {

Snapshot capture(const Simulation& s, const std::string& rng_state) {
  Snapshot snap;
  snap.grains = s.grains;
  snap.springs = s.contacts().records(s.grains);
  snap.box = s.box;
  snap.material = s.material;
  snap.dt = s.dt;
  snap.skin = s.skin;
  snap.time = s.time;
  snap.wall_work = s.wall_work;
  snap.step = s.step;
  snap.rng_state = rng_state;
  if (const PoreStage* pore = find_pore_stage(s)) snap.pore_water = pore->record();
  return snap;
}

void restore(Simulation& s, const Snapshot& snap) {
  s.grains = snap.grains;
  s.box = snap.box;
  s.material = snap.material;
  s.dt = snap.dt;
  s.skin = snap.skin;
  s.time = snap.time;
  s.wall_work = snap.wall_work;
  s.step = snap.step;
  s.relist();
  s.contacts().restore(s.grains, snap.springs);
}

}  // namespace quicksand
