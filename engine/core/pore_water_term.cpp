#include "engine/core/pore_water_term.hpp"

#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/core/kernel_level.hpp"
#include "engine/core/measure.hpp"
#include "engine/pore/remesh.hpp"

namespace quicksand {

PoreWaterTerm::PoreWaterTerm(PoreWaterRecord record, const Grains& g, const Box& box)
    : constraint_(std::move(record.mesh), record.kw, g.size(), record.layer_reference_volume),
      cells_per_part_(record.cells_per_part),
      seed_(record.seed),
      stiffness_over_mass_(record.stiffness_over_mass),
      mesh_stiffness_over_mass_(record.stiffness_over_mass),
      wall_cells_in_layer_(record.wall_cells_in_layer),
      hydraulic_conductivity_(record.hydraulic_conductivity),
      drained_walls_(record.drained_walls),
      drain_pressure_(record.drain_pressure),
      remesh_steps_(std::move(record.remesh_steps)) {
  if (hydraulic_conductivity_ > 0.0)
    constraint_.drain(std::move(record.network), std::move(record.water), record.drained);
  // The contacts' kernel level (QUICKSAND_KERNEL) sets the pore loops': the same bits either way.
  const KernelLevel level = default_kernel_level();
  constraint_.use_avx2(level == KernelLevel::x86_64_v3 || level == KernelLevel::x86_64_v4);
  evaluate(g, box);
  inverted_at_build_ = record.inverted_at_build.value_or(constraint_.inverted_cells());
  initial_water_ = record.initial_water.value_or(constraint_.stored_water() + constraint_.drained_water());
}

PoreWaterTerm::PoreWaterTerm(const PoreWaterTerm& whole, pore::PoreConstraint share)
    : constraint_(std::move(share)),
      cells_per_part_(whole.cells_per_part_),
      seed_(whole.seed_),
      stiffness_over_mass_(whole.stiffness_over_mass_),
      mesh_stiffness_over_mass_(whole.mesh_stiffness_over_mass_),
      wall_cells_in_layer_(whole.wall_cells_in_layer_),
      hydraulic_conductivity_(whole.hydraulic_conductivity_),
      drained_walls_(whole.drained_walls_),
      drain_pressure_(whole.drain_pressure_),
      remesh_steps_(whole.remesh_steps_),
      inverted_at_build_(whole.inverted_at_build_),
      initial_water_(whole.initial_water_) {}

std::unique_ptr<PoreWaterTerm> PoreWaterTerm::share(std::vector<std::int32_t> parts, std::size_t own_begin,
                                                    std::size_t own_end, pore::PoreConstraint::PartGather gather) const {
  return std::unique_ptr<PoreWaterTerm>(
      new PoreWaterTerm(*this, constraint_.share(std::move(parts), own_begin, own_end, std::move(gather))));
}

void PoreWaterTerm::evaluate(const Grains& g, const Box& box) {
  std::vector<Vec3> discarded(g.size());
  constraint_.add_forces(g.position, box.volume(), discarded, kThreadedFrom);
}

void PoreWaterTerm::follow(const PoreWaterTerm& share, const Grains& g, const Box& box) {
  constraint_.take_water(share.constraint_);
  evaluate(g, box);
}

void PoreWaterTerm::add_forces(const Grains& g, Box& box, std::span<Vec3> force,
                               std::size_t threaded_from, double dt) {
  constraint_.add_forces(g.position, box.volume(), force, threaded_from, dt);
  if (!constraint_.has_boundary_layer()) return;
  // E_L = Kw (V_L - V0_L)^2 / (2 V0_L) with dV_L = A_w per unit outward move of wall w.
  for (int w = 0; w < Box::kWalls; ++w) {
    const double push = constraint_.layer_pressure() * box.area(w);
    box.walls[w].force += push;
    box.walls[w].elastic_force += push;
  }
}

PoreWaterRecord PoreWaterTerm::record() const {
  PoreWaterRecord r;
  r.mesh = constraint_.mesh();
  r.kw = constraint_.kw();
  r.cells_per_part = cells_per_part_;
  r.seed = seed_;
  r.stiffness_over_mass = stiffness_over_mass_;
  r.wall_cells_in_layer = wall_cells_in_layer_;
  if (constraint_.has_boundary_layer()) r.layer_reference_volume = constraint_.layer_reference_volume();
  if (const pore::FlowNetwork* network = constraint_.flow_network()) {
    r.hydraulic_conductivity = hydraulic_conductivity_;
    r.drained_walls = drained_walls_;
    r.drain_pressure = drain_pressure_;
    r.network = *network;
    for (std::int32_t p = 0; p < constraint_.water_parts(); ++p) r.water.push_back(constraint_.water(p));
    r.drained = constraint_.drained_water();
  }
  r.remesh_steps = remesh_steps_;
  r.inverted_at_build = inverted_at_build_;
  r.initial_water = initial_water_;
  return r;
}

bool PoreWaterTerm::degraded(double fraction, const Comm* ranks) const {
  const std::size_t own = constraint_.inverted_cells();
  const std::size_t inverted = ranks ? static_cast<std::size_t>(ranks->sum(static_cast<std::int64_t>(own))) : own;
  return inverted > inverted_at_build_ &&
         static_cast<double>(inverted - inverted_at_build_) > fraction * static_cast<double>(constraint_.n_cells());
}

namespace {

// The water of the constraint's last evaluation, as pore::remesh takes it.
struct HeldWater {
  std::vector<double> water, reference;
  std::optional<pore::LayerWater> layer;
};

HeldWater held_water(const pore::PoreConstraint& c) {
  HeldWater h;
  for (std::int32_t p = 0; p < c.n_parts(); ++p) {
    h.water.push_back(c.water(p));
    h.reference.push_back(c.part_reference_volume(p));
  }
  if (c.has_boundary_layer()) h.layer = pore::LayerWater{c.water(c.n_parts()), c.layer_reference_volume(), c.layer_volume()};
  return h;
}

// The grains along the drained walls (none without one), whose cells a draining mesh partitions
// apart and its flow network leaves out.
std::vector<std::uint8_t> drained_wall_grains(const Grains& g, const Box& box, std::uint8_t drained) {
  return drained ? wall_grains(g, box, kDrainedWallReach, drained) : std::vector<std::uint8_t>{};
}

}  // namespace

std::unique_ptr<PoreWaterTerm> PoreWaterTerm::remeshed(const Grains& g, const Box& box, std::int64_t step,
                                                       pore::MeshReport* report) const {
  PoreWaterRecord r = record();
  // The drained walls' cells stay in the mesh (their water carried as every cell's): only the
  // layer's are left out again.
  const std::vector<std::uint8_t> walls = wall_cells_in_layer_ ? wall_grains(g, box) : std::vector<std::uint8_t>{};
  const HeldWater held = held_water(constraint_);
  pore::Remeshed fresh = pore::remesh({constraint_.mesh(), held.water, held.reference, held.layer}, g.position, walls);
  if (report) *report = fresh.report;
  r.mesh = std::move(fresh.mesh);
  pore::CarriedWater& carried = fresh.water;
  if (carried.layer) r.layer_reference_volume = carried.layer->reference;
  if (constraint_.drains()) {
    r.network = pore::flow_network(
        r.mesh, g.position, hydraulic_conductivity_ / kWaterUnitWeight, drained_walls_, constraint_.has_boundary_layer(),
        drain_pressure_, pore::kept_cells(r.mesh.cells, drained_wall_grains(g, box, drained_walls_)));
    r.water = std::move(carried.part_water);
    if (carried.layer) r.water.push_back(carried.layer->water);
  }
  r.remesh_steps.push_back(step);
  r.inverted_at_build.reset();  // counted on the new mesh by the constructor
  auto term = std::make_unique<PoreWaterTerm>(std::move(r), g, box);
  term->mesh_stiffness_over_mass_ = term->constraint_.max_stiffness_over_mass(g.position, g.inv_mass);
  return term;
}

std::vector<std::uint8_t> wall_grains(const Grains& g, const Box& box, double reach, std::uint8_t walls) {
  static_assert(Box::kWalls == pore::kWallBits);
  std::vector<std::uint8_t> bits(g.size(), 0);
  for (std::size_t i = 0; i < g.size(); ++i)
    for (int w = 0; w < Box::kWalls; ++w)
      if ((walls & (1u << w)) && box.gap(w, g.position[i]) < reach * g.radius[i])
        bits[i] |= static_cast<std::uint8_t>(1u << w);
  return bits;
}

std::unique_ptr<PoreWaterTerm> PoreWaterTerm::build(const PoreWaterSpec& spec, const Grains& g,
                                            const Box& box, pore::MeshReport* report) {
  if (spec.wall_cells_in_layer && !spec.boundary_layer)
    throw std::invalid_argument("the wall cells' water needs the boundary layer");
  PoreWaterRecord r;
  const bool drains = spec.hydraulic_conductivity > 0.0 && spec.kw > 0.0;
  // The wall cells: left to the layer, or along the drained walls joined to their neighbours' parts.
  const std::vector<std::uint8_t> drained_grains =
      drains ? drained_wall_grains(g, box, spec.drained_walls) : std::vector<std::uint8_t>{};
  if (!drained_grains.empty())
    r.mesh = pore::build_pore_mesh(g.position, spec.cells_per_part, spec.seed, report, drained_grains,
                                   pore::WallCells::joined);
  else
    r.mesh = pore::build_pore_mesh(g.position, spec.cells_per_part, spec.seed, report,
                                   spec.wall_cells_in_layer ? wall_grains(g, box) : std::vector<std::uint8_t>{});
  if (spec.boundary_layer)
    r.layer_reference_volume = pore::PoreConstraint::boundary_layer_volume(r.mesh, box.volume());
  r.kw = spec.kw;
  r.cells_per_part = spec.cells_per_part;
  r.seed = spec.seed;
  r.wall_cells_in_layer = spec.wall_cells_in_layer;
  // Drainage needs a pressure to flow by (Kw > 0); its network is the geometry of this state.
  if (drains) {
    r.hydraulic_conductivity = spec.hydraulic_conductivity;
    r.drained_walls = spec.drained_walls;
    r.drain_pressure = spec.drain_pressure;
    r.network = pore::flow_network(r.mesh, g.position, spec.hydraulic_conductivity / kWaterUnitWeight,
                                   spec.drained_walls, spec.boundary_layer, spec.drain_pressure,
                                   pore::kept_cells(r.mesh.cells, drained_grains));
  }
  // The bound needs the constraint's boundary faces: evaluate it on the term, then keep it.
  auto term = std::make_unique<PoreWaterTerm>(std::move(r), g, box);
  term->stiffness_over_mass_ = term->constraint_.max_stiffness_over_mass(g.position, g.inv_mass);
  term->mesh_stiffness_over_mass_ = term->stiffness_over_mass_;
  return term;
}

const PoreWaterTerm* find_pore_water(const Simulation& s) {
  for (const auto& term : s.force_terms)
    if (const auto* p = dynamic_cast<const PoreWaterTerm*>(term.get())) return p;
  return nullptr;
}

PoreWaterTerm* find_pore_water(Simulation& s) {
  return const_cast<PoreWaterTerm*>(find_pore_water(std::as_const(s)));
}

PoreMeasures pore_measures(const Simulation& s) {
  const PoreWaterTerm* water = find_pore_water(s);
  if (!water) return {};
  const pore::PoreConstraint& c = water->constraint();
  // A rank's share counts the cells of its own parts (every share holds every part's volume and
  // pressure, so the rest is the whole constraint's on every rank).
  const std::size_t inverted =
      s.ranks() ? static_cast<std::size_t>(s.ranks()->sum(static_cast<std::int64_t>(c.inverted_cells()))) : c.inverted_cells();
  // 0.0 - x rather than -x: an unstrained mesh reads 0, not -0, in the series.
  return {0.0 - c.relative_volume_change(), c.pressure_volume_sum() / s.box.volume(), inverted,
          c.energy(), c.stored_water(), c.drained_water(), water->remeshes(),
          (c.stored_water() + c.drained_water()) / water->initial_water() - 1.0};
}

InversionWatch::InversionWatch(const Simulation& s) {
  if (const PoreWaterTerm* water = find_pore_water(s)) {
    at_start_ = water->constraint().inverted_cells();
    done_ = false;
  }
}

std::string InversionWatch::check(const Simulation& s) {
  if (done_) return {};
  // A rank's share counts the cells of its own parts: every cell on one rank.
  const std::size_t inverted = find_pore_water(s)->constraint().inverted_cells();
  const std::size_t now = s.ranks() ? static_cast<std::size_t>(s.ranks()->sum(static_cast<std::int64_t>(inverted))) : inverted;
  if (now <= at_start_) return {};
  done_ = true;
  std::ostringstream w;
  w.precision(3);
  w << "quicksand: warning: at step " << s.step << " (axial strain eps_z = "
    << axial_strain(s.box) << ") " << now - at_start_
    << " pore cell(s) turned inside out (V <= 0, " << now << " of "
    << find_pore_water(s)->constraint().n_cells()
    << " now): the fixed mesh no longer follows the pore space there; series.csv counts them "
       "(inverted_cells)\n";
  return w.str();
}

std::vector<PoreCellRecord> pore_records(const Simulation& s) {
  const PoreWaterTerm* water = find_pore_water(s);
  if (!water) return {};
  const pore::PoreConstraint& c = water->constraint();
  const pore::PoreMesh& mesh = c.mesh();
  std::vector<PoreCellRecord> out(c.n_cells());
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double v = c.cell_volume(k), v0 = mesh.reference_volume[k];
    const std::int32_t p = mesh.part[k];
    out[k] = {mesh.cells[k], p, c.part_pressure(p), 1.0 - v / v0, v, v0, v <= 0.0,
              c.water(p) / c.part_reference_volume(p) - 1.0, c.inflow(p)};
  }
  return out;
}

std::string summary(const pore::MeshReport& r) {
  std::ostringstream s;
  s.precision(3);
  s << r.n_cells << " cells (" << r.n_slivers << " slivers, smallest " << r.min_relative_volume
    << " of the mean volume), " << r.n_parts << " parts of " << r.cells_per_part_mean << " +- "
    << r.cells_per_part_std << " cells, built in " << r.triangulation_seconds + r.partition_seconds
    << " s (triangulation " << r.triangulation_seconds << " s, partition " << r.partition_seconds
    << " s)";
  if (r.wall_cells_left_out + r.cut_off_cells_left_out > 0)
    s << "; " << r.wall_cells_left_out << " wall cells and " << r.cut_off_cells_left_out
      << " cells cut off by them left to the boundary layer";
  if (r.wall_cells_joined > 0)
    s << "; " << r.wall_cells_joined << " cells along the drained walls joined to their neighbours' parts";
  return s.str();
}

}  // namespace quicksand
