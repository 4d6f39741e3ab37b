// The state of a run and one time step: an ordered sequence of steps (integrate, relist when stale,
// contact forces, wall forces, extra force terms such as pore water, integrate, servo). Everything needed
// to continue is plain data here, which is what a checkpoint stores.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "engine/core/contacts.hpp"
#include "engine/core/grains.hpp"
#include "engine/core/halo.hpp"
#include "engine/core/material.hpp"
#include "engine/core/reduce.hpp"
#include "engine/core/force_term.hpp"
#include "engine/core/walls.hpp"

namespace quicksand {

struct AffineMap;  // simulation.cpp: the box's stretch over one step

struct StepReport {
  ContactStats contacts;
  bool relisted = false;
};

class Simulation {
 public:
  Grains grains;
  Box box;
  Material material;
  double dt = 0.0;       // s
  double skin = 0.0;     // m, neighbour-list skin
  std::int64_t step = 0;
  double time = 0.0;     // s
  // J, work done on the grains since the start by the walls and, with `box.affine`, by the box's
  // stretch carried into the sample (the energy budget of the blow-up guard).
  double wall_work = 0.0;
  // 1/s: a background viscous force -c m v and torque -c I omega on every grain, for bringing a
  // sample to rest: a packing of frictionless grains at the jamming point creeps along motions
  // that load no contact, which neither the contact dashpots nor a force-proportional damping
  // can stop. It only dissipates. 0 in every physical stage (the runner decides when it acts).
  double damping = 0.0;
  std::vector<std::unique_ptr<ForceTerm>> force_terms;
  // Loops over fewer grains run on one thread (reduce.hpp); results do not depend on it.
  std::size_t threaded_from = kTeamFrom;
  // One rank's share of a distributed run (halo.hpp), set by its Domain; null in one process.
  Halo* halo = nullptr;

  // Sorts the grains spatially (once, before any history exists), lists the contacts and
  // evaluates the forces of the initial state, which the first half-kick needs.
  void prepare(bool sort_grains = true);
  // Lists the contacts and evaluates forces without reordering (after a checkpoint restore).
  void relist();
  StepReport advance();
  // Switches the affine stretch on or off (Box::affine). Under it the grains' velocities are their
  // motion relative to the stretch, so each free grain gains or loses the stretch's velocity at
  // its centre, at the walls' present speeds: a shear that follows an affine compression starts
  // from the same motion, and its walls' dashpots see the same approach speeds.
  void set_affine(bool on);
  // Re-evaluates the forces of the current state without advancing any spring (the start of a
  // run, or after a change of force terms, or of the material or masses once relisted: the pairs'
  // and the walls' dashpots are set at relist).
  ContactStats refresh_forces() { return evaluate_forces(0.0, 0.0); }

  const Contacts& contacts() const { return contacts_; }
  Contacts& contacts() { return contacts_; }
  const StepReport& last_report() const { return report_; }
  std::size_t bytes() const { return grains.bytes() + contacts_.bytes(); }
  double force_terms_omega2() const;
  // The neighbour grid's extent: the box and a margin.
  Bounds list_bounds() const;
  // The grains this process owns: all of them, or a rank's own (Halo::owned); and the ranks whose
  // sums a reduction over them joins (null in one process).
  GrainRange owned() const { return halo ? halo->owned() : GrainRange{0, grains.size()}; }
  const Comm* ranks() const { return halo ? &halo->ranks() : nullptr; }

 private:
  // Forces at the current positions; springs advance by v_t * spring_dt (dt inside a step), and
  // with kick_dt > 0 the velocities then take the half kick of velocity Verlet.
  ContactStats evaluate_forces(double spring_dt, double kick_dt);
  // The half kick, drift and new forces of a step (relisting between them when stale). Under a map
  // it returns the sample's response (sample_response) as the team made it beside the forces,
  // unless the pairs were relisted.
  std::optional<SampleResponse> drift_and_forces(const AffineMap* map);
  class ForcePass;  // simulation.cpp: one evaluation of the forces by a team of threads
  Contacts contacts_;
  StepReport report_;
};

}  // namespace quicksand
