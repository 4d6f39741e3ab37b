#include "engine/core/saved_state.hpp"

namespace quicksand {
namespace {

// The plain fields a simulation and its saved state share, copied either way.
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

SavedState capture(const Simulation& s, const std::string& rng_state) {
  SavedState saved;
  copy_plain_state(saved, s);
  saved.springs = s.contacts().records(s.grains);
  saved.rng_state = rng_state;
  if (const PoreWaterTerm* pore = find_pore_water(s)) saved.pore_water = pore->record();
  return saved;
}

void restore(Simulation& s, const SavedState& saved) {
  copy_plain_state(s, saved);
  s.relist();
  s.contacts().restore(s.grains, saved.springs);
}

void restore_with_pore_water(Simulation& s, const SavedState& saved) {
  restore(s, saved);
  s.force_terms.clear();
  if (saved.pore_water) s.force_terms.push_back(std::make_unique<PoreWaterTerm>(*saved.pore_water, s.grains, s.box));
}

}  // namespace quicksand
