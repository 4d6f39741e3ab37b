// One rank's share of a distributed run (docs/architecture.md, "Ranks"). The grains keep the global
// order one process gives them (Simulation::prepare's spatial sort), and each rank owns a run of
// that order made of whole reduction blocks, balanced on the load (the listed pairs and the grains,
// each counted as one): so a rank's own grains sum their pairs, and the ranks' blocks their
// reductions, exactly as one process does, and a run gives the same bits on any number of ranks.
// Each rank also holds ghost copies of the other ranks' grains within reach of a pair with its own
// (their own radius, the largest radius and the skin from their bounding box), chosen anew at
// every relist and updated after every drift; a rank lists only the pairs with a grain of its own.
// When the ranks' loads drift apart, a relist moves the cuts (rebalance()).
//
// With pore water each rank sums the volumes of the parts whose lowest grain it owns and evaluates
// the faces at its own grains, from its share of the term (pore::PoreConstraint::share), holding
// the grains those read as ghosts too; every step the ranks gather the parts' volumes and
// pressures (every rank then holds all of them, and steps a drained network alike).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/core/comm.hpp"
#include "engine/core/contacts.hpp"
#include "engine/core/halo.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/saved_state.hpp"
#include "engine/core/simulation.hpp"

namespace quicksand {

// A fresh contact list on the grains as they now stand (the pairs with a grain in `kept`), with
// the springs of the pairs it holds (by grain ids; the others are dropped).
void relist_with_springs(Simulation& s, const std::vector<SpringRecord>& springs,
                         GrainRange kept = {0, static_cast<std::size_t>(-1)});

class Domain final : public Halo {
 public:
  // `whole`: the whole sample prepared (sorted, listed, its forces evaluated), alike on every rank;
  // std::invalid_argument for what a distributed step does not do (a force term but pore water).
  // `starts`: the cuts to start from (see starts(); at block boundaries), empty: balanced on the
  // load.
  Domain(const Simulation& whole, const Comm& ranks, std::vector<std::size_t> starts = {});
  Domain(const Domain&) = delete;
  Domain& operator=(const Domain&) = delete;

  // This rank's simulation: step it with advance() on every rank alike.
  Simulation& local() { return local_; }
  const Simulation& local() const { return local_; }
  // The global index where each rank's grains start, and the end (size ranks + 1).
  const std::vector<std::size_t>& starts() const { return starts_; }
  std::size_t ghosts() const { return local_.grains.size() - (owned_.end - owned_.begin); }
  // The largest rank's load over the mean past which a relist moves the ownership cuts,
  // where that evens them (Domain::rebalance), and how often it has.
  static constexpr double kImbalance = 0.10;
  int rebalances() const { return rebalances_; }
  // The local simulation's share of the pore water (null: a dry run).
  const PoreWaterTerm* pore_water() const { return pore_; }

  // Collectives: the whole sample's grains in global order, and its springs (every pair with
  // history once, as Contacts::records gives them, ordered by the pair's global indices).
  Grains gather_grains() const;
  std::vector<SpringRecord> gather_springs() const;
  // A collective: the whole sample's saved state from each rank's capture of its share (`share`,
  // its own grains `owned` then), as capture() of the whole sample would have made it.
  SavedState gather_saved(const SavedState& share, GrainRange owned) const;
  // This rank's part of the whole sample's saved state, from `share` as above: its own grains and
  // the springs of the pairs whose first grain it owns, which are a run of the whole state's rows
  // of each (the ranks' parts in rank order are the whole sample's); the rest as `share` has it.
  static SavedState own_part(SavedState share, GrainRange owned);

  // A collective: the pore water becomes `whole`'s (the whole sample's term, built alike on every
  // rank from the same state: a remesh), this rank's share of it taken under the present cuts.
  void replace_pore_water(const PoreWaterTerm& whole);

  GrainRange owned() const override { return owned_; }
  const Comm& ranks() const override { return ranks_; }
  bool exchange(Simulation& s, bool stale) override;
  void relist(Simulation& s) override;
  void fill_ghosts(std::vector<int>& values) const override;

 private:
  void take_own(Simulation& s, const Grains& whole);
  Grains gather_own(const Grains& g, GrainRange own) const;
  static std::vector<SpringRecord> own_springs(const std::vector<SpringRecord>& records, const Grains& g,
                                              GrainRange own);
  void share_pore_water(const PoreWaterTerm& from);
  bool rebalance(Simulation& s);
  void renew(Simulation& s, const PoreWaterTerm* water);
  void gather_parts(std::span<double> volume, std::span<double> pressure) const;
  // Each rank sends value(i) (a T) of its grains the others hold as ghosts; take(i, value) gets
  // the owner's for each ghost i of this rank.
  template <class T, class Value, class Take>
  void to_ghosts(Value value, Take take) const;
  bool wanted(int rank, std::size_t own) const { return !wanted_.empty() && wanted_[rank][own]; }
  void take_ghosts(Simulation& s);
  void list_contacts(Simulation& s, const std::vector<SpringRecord>& springs);

  const Comm& ranks_;
  std::vector<std::size_t> starts_;
  double reach_ = 0.0;  // m: the largest radius and the skin (a ghost's own radius added)
  Simulation local_;
  std::vector<std::int64_t> global_;  // each local grain's global index
  GrainRange owned_;
  // Per rank: the local indices of this rank's grains it holds as ghosts, and of the ghosts it owns.
  std::vector<std::vector<std::int32_t>> send_, receive_;
  // Pore water: the local term, this rank's parts and every rank's in rank order (the order of
  // the gather), and per rank which of this rank's grains (from its first) its share reads.
  PoreWaterTerm* pore_ = nullptr;
  std::vector<std::int32_t> my_parts_, parts_by_rank_;
  std::vector<std::vector<char>> wanted_;
  int rebalances_ = 0;
};

}  // namespace quicksand
