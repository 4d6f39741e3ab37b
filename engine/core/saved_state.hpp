// Everything a run needs to continue bit-identically, as plain data: what checkpoints store and
// what the blow-up guard keeps in memory as the last good state.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/contacts.hpp"
#include "engine/core/grains.hpp"
#include "engine/core/material.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/walls.hpp"

namespace quicksand {

// Where the stage a state belongs to began (RunOptions::restart): a continuation counts the
// scene's steps, its output intervals and its energy budget from there, as the uninterrupted
// stage does.
struct StageOrigin {
  std::int64_t start_step = 0;
  double energy_reference = 0.0;  // J: the mechanical energy at the start less the walls' work by then
};

// Where a cyclic stage is in its cycles, as far as its stop needs (CycleWatch): the cycle its
// last check fell in (-1: none yet) and the range of eps_z over that cycle's checks.
struct CycleProgress {
  std::int64_t cycle = -1;
  double strain_low = 0.0, strain_high = 0.0;
};

struct SavedState {
  Grains grains;  // in the engine's local order (the order of the sums)
  std::vector<SpringRecord> springs;
  Box box;
  Material material;
  double dt = 0.0, skin = 0.0, time = 0.0, wall_work = 0.0;
  double damping = 0.0;  // 1/s, Simulation::damping: the stored forces include it
  std::int64_t step = 0;
  std::string rng_state;  // the scene RNG (std::mt19937_64 text form)
  std::optional<PoreWaterRecord> pore_water;  // the pore-water term, when the run has one
  StageOrigin stage;
  CycleProgress cycle;
};

SavedState capture(const Simulation& s, const std::string& rng_state);
// Puts the saved state into s and relists its contacts. Force terms are left as they are: the
// caller decides whether the scene continues the saved pore water (PoreWaterTerm from the record).
void restore(Simulation& s, const SavedState& saved);
// restore() with the saved pore water as the force term: the state exactly as it was, to look
// at (the last good state of a blown-up run), not to continue with another scene.
void restore_with_pore_water(Simulation& s, const SavedState& saved);

}  // namespace quicksand
