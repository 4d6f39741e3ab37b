#include "engine/simulation.hpp"

#include <algorithm>
#include <array>
#include <numeric>

#include "engine/reduce.hpp"

namespace quicksand {
namespace {

template <class T>
void permute(std::vector<T>& v, const std::vector<std::int32_t>& order) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v = std::move(out);
}

void half_kick(Grains& g, std::size_t i, double dt) {
  g.velocity[i] += (0.5 * dt * g.inv_mass[i]) * g.force[i];
  g.angular_velocity[i] += (0.5 * dt * g.inv_inertia[i]) * g.torque[i];
}

void damp(Grains& g, std::size_t i, double c) {
  if (g.inv_mass[i] == 0.0) return;  // a fixed grain
  g.force[i] -= (c / g.inv_mass[i]) * g.velocity[i];
  g.torque[i] -= (c / g.inv_inertia[i]) * g.angular_velocity[i];
}

// The velocity-dependent terms read the half-step velocities, as the contact dashpots do.
void damp_and_half_kick(Grains& g, std::size_t i, double c, double dt) {
  if (c > 0.0) damp(g, i, c);
  if (dt > 0.0) half_kick(g, i, dt);
}

// The first half kick and the drift in one pass over the grains (the arrays are read once);
// returns whether a grain has left its neighbour-list reference (NaN counts).
bool kick_and_drift(Grains& g, double dt, const NeighbourList& list) {
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  const auto reference = list.reference();
  const bool listed = reference.size() == g.size();
  const double limit2 = list.stale_distance2();
  bool stale = !listed;
#pragma omp parallel for schedule(static) reduction(|| : stale) if (n > static_cast<std::int64_t>(parallel_threshold))
  for (std::int64_t i = 0; i < n; ++i) {
    half_kick(g, static_cast<std::size_t>(i), dt);
    g.position[i] += dt * g.velocity[i];
    stale = stale || !listed || !(norm2(g.position[i] - reference[i]) <= limit2);
  }
  return stale;
}

}  // namespace

Bounds Simulation::list_bounds() const {
  // The walls bound the grains; a margin of one largest diameter keeps grains pressed into a
  // wall (or strays) inside the grid's edge cells.
  Bounds b = box.bounds();
  const double r = grains.size() ? *std::max_element(grains.radius.begin(), grains.radius.end()) : 0;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] -= 2 * r;
    b.hi[a] += 2 * r;
  }
  return b;
}

void Simulation::prepare(bool sort_grains) {
  if (sort_grains && grains.size() > 1) {
    const double r = *std::max_element(grains.radius.begin(), grains.radius.end());
    const auto order = spatial_order(grains.position, list_bounds(), 2.0 * r + skin);
    permute(grains.id, order);
    permute(grains.position, order);
    permute(grains.velocity, order);
    permute(grains.angular_velocity, order);
    permute(grains.force, order);
    permute(grains.torque, order);
    permute(grains.radius, order);
    permute(grains.inv_mass, order);
    permute(grains.inv_inertia, order);
  }
  relist();
  // Velocity Verlet starts from the forces of the state; a restored state brings its own.
  refresh_forces();
}

void Simulation::relist() {
  contacts_.relist(grains, list_bounds(), skin, material);
  report_ = {};
}

ContactStats Simulation::evaluate_forces(double spring_dt, double kick_dt) {
  report_.contacts =
      contacts_.compute(grains, ContactConstants::of(material, spring_dt), material.rolling());
  const auto finish = [&](std::size_t i) { damp_and_half_kick(grains, i, damping, kick_dt); };
  if (stages.empty()) {
    // Walls are the last forces: each grain takes its damping and half kick as soon as it has them.
    box.add_contact_forces(grains, material, finish);
    return report_.contacts;
  }
  box.add_contact_forces(grains, material);
  for (auto& s : stages) s->add_forces(grains, box, grains.force);
  const std::int64_t n = static_cast<std::int64_t>(grains.size());
#pragma omp parallel for schedule(static) if (n > static_cast<std::int64_t>(parallel_threshold))
  for (std::int64_t i = 0; i < n; ++i) finish(static_cast<std::size_t>(i));
  return report_.contacts;
}

StepReport Simulation::advance() {
  report_.relisted = kick_and_drift(grains, dt, contacts_.list());
  std::array<double, Box::kWalls> force_before{};
  for (int w = 0; w < Box::kWalls; ++w) force_before[w] = box.walls[w].force;
  const std::array<double, Box::kWalls> moves = box.advance(dt);
  if (report_.relisted) contacts_.relist(grains, list_bounds(), skin, material);
  evaluate_forces(dt, dt);
  // The walls' work on the grains and the water (they push out, a wall moves in) by the trapezoid
  // rule: the force before the move alone undercounts a stiff push by k dx^2 / 2 every step, and
  // the servo's step-to-step moves on the boundary layer (k = Kw A^2 / V_L) made that several times
  // the energy stored in a liquefying shear, tripping the blow-up guard.
  for (int w = 0; w < Box::kWalls; ++w)
    wall_work += 0.5 * (force_before[w] + box.walls[w].force) * moves[w];
  box.update_speeds(material.kn, dt);
  ++step;
  time += dt;
  return report_;
}

double Simulation::stages_omega2() const {
  double w2 = 0.0;
  for (const auto& s : stages) w2 += s->max_stiffness_over_mass(grains);
  return w2;
}

}  // namespace quicksand
