// The pore-water constraint of engine/pore (docs/physics.md section 3) as a force term of the
// simulation, and what a checkpoint keeps of it. CGAL stays behind build_pore_mesh.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/pore/pore_constraint.hpp"
#include "engine/pore/pore_mesh.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/force_term.hpp"

namespace quicksand {

// [pore_water] (docs/physics.md section 3): the undrained pore-water constraint on the Delaunay cells of
// the grain centres. The mesh is built from the centres at the start of the run (`build = "start"`,
// after set-up or restart) unless the restarted checkpoint holds one, which then carries on. By
// default it is kept for the whole run (the paper's strains are small); `remesh_inverted` rebuilds
// it when grains have passed through its cells' faces, carrying the water over (pore/remesh.hpp).
struct PoreWaterSpec {
  double kw = 10e6;              // Pa, bulk modulus of the water (Table I)
  double cells_per_part = 33.0;  // Nc, mean cells per part (the paper: 33; 3 in its conclusion)
  int seed = 1;                  // METIS seed
  // The water between the mesh's hull and the walls as one more part (pore/pore_constraint.hpp);
  // false: the paper's hull-only mesh, whose boundary layer drains freely.
  bool boundary_layer = true;
  // The cells with three corners on grains touching the same wall (centre within 1.05 of its
  // radius from it) left out of the parts, their water in the boundary layer: the flat cells
  // along the walls whose stiffness sets the wet time step (docs/stability.md). Needs the layer.
  bool wall_cells_in_layer = false;
  // Drainage (docs/physics.md section 3): the hydraulic conductivity K (m/s; 0, the default: every
  // part undrained, the paper's model), its water flowing between the parts at (K / gamma_w) A / L
  // times their pressure difference, and out through the walls of `drained_walls` (bit w for wall
  // w) held at `drain_pressure[w]` Pa (0: open). Drained walls need the hull-only mesh
  // (boundary_layer = false).
  double hydraulic_conductivity = 0.0;
  std::uint8_t drained_walls = 0;
  std::array<double, 6> drain_pressure{};
  // Remeshing: at a check where more than this fraction of the cells have turned inside out
  // (V <= 0) since the mesh was built, the centres are triangulated again and each new cell takes
  // the water of the old cells it overlaps and the part of the one it overlaps most (docs/physics.md
  // section 3, "Remeshing").
  // Absent: never (the paper's model, and today's results to the bit).
  std::optional<double> remesh_inverted{};
};

// gamma_w = rho_w g, N/m^3 (water at 1000 kg/m^3, g = 9.81 m/s^2): K / gamma_w is the mobility
// k / mu of Darcy's law, m^2 / (Pa s).
inline constexpr double kWaterUnitWeight = 9810.0;

// The term as plain data: the mesh with its partition and reference volumes (a restart must reuse
// them: rebuilding would act as a drainage event), the boundary layer's reference volume V0_L
// (none: the paper's hull-only mesh), the settings it was built with, and the pore stiffness bound
// of the state it was built on.
struct PoreWaterRecord {
  pore::PoreMesh mesh;
  std::optional<double> layer_reference_volume;  // m^3
  double kw = 0.0;                               // Pa
  double cells_per_part = 0.0;       // Nc asked for (the mesh has its own achieved mean)
  int seed = 0;                      // METIS seed
  double stiffness_over_mass = 0.0;  // 1/s^2
  bool wall_cells_in_layer = false;  // built with wall_cells = "layer" (a restart must ask the same)
  // Drainage: K (m/s; 0 undrained, the rest then empty), the drained walls and their pressures
  // (Pa), the flow network of
  // the geometry the mesh was built on, the water each part stores (m^3, the layer's last) and
  // the water drained so far (m^3).
  double hydraulic_conductivity = 0.0;
  std::uint8_t drained_walls = 0;
  std::array<double, 6> drain_pressure{};
  pore::FlowNetwork network;
  std::vector<double> water;
  double drained = 0.0;
  // The mesh's history: the steps at which it was rebuilt (ascending; empty: built once), and how
  // many of its cells were flat or inverted (V <= 0) where it was built, which the remesh trigger
  // counts from (absent, in checkpoints from before remeshing: counted where it is restored).
  std::vector<std::int64_t> remesh_steps;
  std::optional<std::size_t> inverted_at_build;
  // The water (stored and drained, m^3) when the first mesh was built, which remeshing and drainage
  // conserve (absent: the water where it is restored).
  std::optional<double> initial_water;
};

// A grain touches a wall when its centre lies within kWallTouch times its radius of it (a grain at
// rest against a wall overlaps it a little; the margin takes the ones a hair away).
inline constexpr double kWallTouch = 1.05;
// A grain lies along a drained wall when its centre is within kDrainedWallReach radii of it: the
// first layer of grains there, touching the wall or nearly. The flat cells with three corners on
// them would make parts of their own along the wall, thin ones that resist the flow to it: a
// draining mesh partitions without them, joins each to a neighbour's part, and leaves them out of
// the flow network's geometry (docs/physics.md, "Drainage"; 1.05 radii leaves some of them in, 1.5
// and 2 alike take the layer).
inline constexpr double kDrainedWallReach = 1.5;
// Per grain, bit w set where its centre lies within `reach` radii of wall w of the box, for the
// walls whose bits `walls` has (for build_pore_mesh's wall_grains).
std::vector<std::uint8_t> wall_grains(const Grains& g, const Box& box, double reach = kWallTouch,
                                      std::uint8_t walls = 0x3f);

class PoreWaterTerm final : public ForceTerm {
 public:
  // Validates the record against the grains (std::invalid_argument) and evaluates the volumes at
  // the grains' positions and the box's, so that energy() and the measures describe this state
  // from the start (a restored state keeps its stored grain and wall forces, which already hold the
  // pore forces).
  PoreWaterTerm(PoreWaterRecord record, const Grains& g, const Box& box);
  // Triangulates the grains' current centres and partitions the cells (build_pore_mesh; `report`
  // may be null), takes the boundary layer's V0_L from the box if the spec asks for the layer, then
  // bounds the pore stiffness on them. The mesh holds local grain indices: the grains must be in
  // their final order (Simulation::prepare sorts them), never reordered after.
  static std::unique_ptr<PoreWaterTerm> build(const PoreWaterSpec& spec, const Grains& g,
                                          const Box& box, pore::MeshReport* report);

  // Whether more than `fraction` of the cells have turned inside out since the mesh was built.
  // On a rank's share (its own parts' cells) with the `ranks`: their counts summed, a collective.
  bool degraded(double fraction, const Comm* ranks = nullptr) const;
  // The term on a new mesh of the grains' current centres (the same wall cells and drainage; its
  // parts inherited from this mesh's, pore::remesh), holding the water this one holds now; `step`
  // joins the remesh history. It keeps this term's pore stiffness bound, the one the stage's dt
  // was chosen from, so that dt stays and a restart picks it again; the new mesh's own bound is
  // mesh_stiffness_over_mass(), which the run loop checks dt against. `report` may be null.
  std::unique_ptr<PoreWaterTerm> remeshed(const Grains& g, const Box& box, std::int64_t step,
                                          pore::MeshReport* report) const;
  // The bound of the mesh itself (the stored one unless remeshed in this process), and taking it as
  // the bound that sets dt: for a run that stops because dt exceeds it, so its restart picks anew.
  double mesh_stiffness_over_mass() const { return mesh_stiffness_over_mass_; }
  void adopt_mesh_stiffness() { stiffness_over_mass_ = mesh_stiffness_over_mass_; }
  std::size_t remeshes() const { return remesh_steps_.size(); }
  double initial_water() const { return initial_water_; }

  // This rank's share of the term (engine/parallel/domain.hpp; pore::PoreConstraint::share): the
  // same settings, bound and history; relocate_share() before its first add_forces.
  std::unique_ptr<PoreWaterTerm> share(std::vector<std::int32_t> parts, std::size_t own_begin, std::size_t own_end,
                                       pore::PoreConstraint::PartGather gather) const;
  void relocate_share(std::span<const std::int64_t> global_of_local, std::pair<std::size_t, std::size_t> own) {
    constraint_.relocate(global_of_local, own);
  }
  // The whole sample's term after the ranks' steps: the share's water, the volumes and pressures at g
  // (the same bits as the ranks': the same sums of the same positions).
  void follow(const PoreWaterTerm& share, const Grains& g, const Box& box);

  const char* name() const override { return "pore_water"; }
  // The grains' pore forces, and the boundary layer's push u_L A on every wall: a static push, so
  // the servo balances it with the contacts' elastic part (the walls' stress is the total stress).
  void add_forces(const Grains& g, Box& box, std::span<Vec3> force, std::size_t threaded_from,
                  double dt) override;
  // The bound of the state the mesh was built on (after remeshes, the stage's first mesh's), not
  // of g: the time step is chosen from it once per stage, and a restart must choose the same one
  // to continue bit-identically. The bound moves with the strain only as much
  // as the cell volumes do (small, docs/physics.md section 3).
  double max_stiffness_over_mass(const Grains&) const override { return stiffness_over_mass_; }
  double energy() const override { return constraint_.energy(); }

  const pore::PoreConstraint& constraint() const { return constraint_; }
  double cells_per_part() const { return cells_per_part_; }
  int seed() const { return seed_; }
  bool wall_cells_in_layer() const { return wall_cells_in_layer_; }
  double hydraulic_conductivity() const { return hydraulic_conductivity_; }
  std::uint8_t drained_walls() const { return drained_walls_; }
  const std::array<double, 6>& drain_pressure() const { return drain_pressure_; }
  PoreWaterRecord record() const;

 private:
  PoreWaterTerm(const PoreWaterTerm& whole, pore::PoreConstraint share);
  void evaluate(const Grains& g, const Box& box);  // the state at g, its forces discarded

  pore::PoreConstraint constraint_;
  double cells_per_part_;
  int seed_;
  double stiffness_over_mass_;
  double mesh_stiffness_over_mass_;
  bool wall_cells_in_layer_;
  double hydraulic_conductivity_;
  std::uint8_t drained_walls_;
  std::array<double, 6> drain_pressure_;
  std::vector<std::int64_t> remesh_steps_;
  std::size_t inverted_at_build_;
  double initial_water_;
};

// The simulation's pore-water term, or null for a dry run.
const PoreWaterTerm* find_pore_water(const Simulation& s);
PoreWaterTerm* find_pore_water(Simulation& s);

// The pore-water measures of docs/physics.md section 4 after the last force evaluation; all zero for a
// dry run (series.csv has no blanks).
struct PoreMeasures {
  // Volumetric strain of the pore network, 1 - sum V / sum V0: compression positive like the
  // sample's eps_v (PoreConstraint::relative_volume_change is the opposite, the sign of Eq. 20).
  double eps_v_cells = 0.0;
  // Pa, bulk pore pressure: (sum over cells of u V + u_L V_L) / V_box, the whole water's mean (the
  // layer's term is 0 without one: the paper's u_b)
  double u_b = 0.0;
  std::size_t inverted_cells = 0;  // cells with V <= 0
  double energy = 0.0;             // J, stored in the water
  // m^3: the water the parts store (sum W_P, the layer's included), and what has drained out;
  // their sum is constant (drainage and remeshing conserve water).
  double water = 0.0, drained = 0.0;
  std::size_t remeshes = 0;  // rebuilds of the mesh so far (pore_water.remesh_inverted)
  // (water + drained) over the water when the first mesh was built, less 1: 0 to round-off while
  // the water is conserved (the hull-only mesh's free water is not: its hull moves).
  double water_balance = 0.0;
};
PoreMeasures pore_measures(const Simulation& s);

// Without remeshing the mesh is kept fixed (docs/physics.md section 3: the paper's strains are small), so at
// large strain grains move through the faces of their cells and fold them over (V <= 0). An inverted cell
// does no numerical harm (only a part's V0_P is divided by), but it shows that the mesh no longer
// describes the pore space around it. The run loop asks this watch at each check: it gives one
// warning line, with the step and the axial strain, the first time more cells are inverted than at
// the start of the run (a lattice's slivers, or a continued large-strain run, may start inverted).
class InversionWatch {
 public:
  explicit InversionWatch(const Simulation& s);
  // The warning, once; empty before, after and in a dry run. `s` may be a rank's share (the ranks'
  // counts summed: a collective).
  std::string check(const Simulation& s);

 private:
  std::size_t at_start_ = 0;
  bool done_ = true;
};

// One pore cell after the last force evaluation, as the pores file of a snapshot holds it.
struct PoreCellRecord {
  pore::Cell grains;                // local grain indices of the corners
  std::int32_t partition = 0;       // the cell's part
  double pore_pressure = 0.0;       // Pa, its part's u_P
  double volumetric_strain = 0.0;   // of the cell, 1 - V / V0: compression positive like eps_v
  double volume = 0.0;              // V, m^3, signed
  double reference_volume = 0.0;    // V0, m^3
  bool inverted = false;            // V <= 0
  // Its part's water: stored change (W_P - V0_P) / V0_P (0 undrained; < 0 drained out), and net
  // inflow over the last step (m^3/s).
  double water_change = 0.0;
  double inflow = 0.0;
};
// Every cell in mesh order; empty for a dry run.
std::vector<PoreCellRecord> pore_records(const Simulation& s);

// One line for the log: cells, slivers, parts and their spread, build time.
std::string summary(const pore::MeshReport& r);

}  // namespace quicksand
