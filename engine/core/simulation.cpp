#include "engine/core/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "engine/core/reduce.hpp"
#include "engine/core/sample_response.hpp"
#include "engine/core/team_region.hpp"

namespace quicksand {

// The box's strain over one step as a map of points: per axis, a stretch about the box's centre
// by the ratio of its lengths. A translation of the box is not carried: grains are moved by the
// walls' contacts then, or a sample whose walls drift together would ride along with them, never
// loading the wall it leaves.
struct AffineMap {
  Vec3 centre, scale;
  Vec3 shrink;  // 1 - 1 / scale, once per step rather than per grain
  AffineMap(const Bounds& before, const Bounds& after) {
    for (int a = 0; a < 3; ++a) {
      centre[a] = 0.5 * (before.lo[a] + before.hi[a]);
      scale[a] = (after.hi[a] - after.lo[a]) / (before.hi[a] - before.lo[a]);
      shrink[a] = 1.0 - 1.0 / scale[a];
    }
  }
  // An axis that did not stretch is left alone: c + (x - c) would round x.
  Vec3 operator()(const Vec3& x) const {
    Vec3 y = x;
    for (int a = 0; a < 3; ++a)
      if (scale[a] != 1.0) y[a] = centre[a] + (x[a] - centre[a]) * scale[a];
    return y;
  }
  // The displacement the map gave the point now at y.
  Vec3 displacement(const Vec3& y) const {
    Vec3 d;
    for (int a = 0; a < 3; ++a) d[a] = (y[a] - centre[a]) * shrink[a];
    return d;
  }
};

namespace {

template <class T>
void permute(std::vector<T>& v, const std::vector<std::int32_t>& order) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v = std::move(out);
}

// A grain's damping and half kick on the arrays' own pointers: through the vectors of Grains the
// compiler reloads every pointer after each store (a double might alias it).
class GrainKick {
 public:
  GrainKick(Grains& g, double damping, double dt)
      : velocity_(g.velocity.data()),
        spin_(g.angular_velocity.data()),
        force_(g.force.data()),
        torque_(g.torque.data()),
        inv_mass_(g.inv_mass.data()),
        inv_inertia_(g.inv_inertia.data()),
        damping_(damping),
        dt_(dt),
        half_dt_(0.5 * dt) {}

  [[gnu::always_inline]] void half_kick(std::size_t i) const {
    velocity_[i] += (half_dt_ * inv_mass_[i]) * force_[i];
    spin_[i] += (half_dt_ * inv_inertia_[i]) * torque_[i];
  }
  // The velocity-dependent terms read the half-step velocities, as the contact dashpots do.
  [[gnu::always_inline]] void damp_and_half_kick(std::size_t i) const {
    if (damping_ > 0.0 && inv_mass_[i] != 0.0) {  // (a fixed grain has no mass to damp)
      force_[i] -= (damping_ / inv_mass_[i]) * velocity_[i];
      torque_[i] -= (damping_ / inv_inertia_[i]) * spin_[i];
    }
    if (dt_ > 0.0) half_kick(i);
  }

 private:
  Vec3* const velocity_;
  Vec3* const spin_;
  Vec3* const force_;
  Vec3* const torque_;
  const double* const inv_mass_;
  const double* const inv_inertia_;
  const double damping_, dt_, half_dt_;
};

// The first half kick and the drift in one pass over the grains of `range` (the arrays are read
// once), the free centres then carried by `map` if given; returns whether one of `owned` has left
// its neighbour-list reference (NaN counts). (A ghost's drift is overwritten by its owner's.)
bool kick_and_drift(Grains& g, double dt, const NeighbourList& list, const AffineMap* map,
                    GrainRange range, GrainRange owned) {
  const auto reference = list.reference();
  const bool listed = reference.size() == g.size();
  const double limit2 = list.stale_distance2();
  bool stale = !listed;
  const GrainKick kick(g, 0.0, dt);
  for (std::size_t i = range.begin; i < range.end; ++i) {
    kick.half_kick(i);
    g.position[i] += dt * g.velocity[i];
    if (map && !g.fixed(i)) g.position[i] = (*map)(g.position[i]);
    const bool own = i >= owned.begin && i < owned.end;
    stale = stale || !listed || (own && !(norm2(g.position[i] - reference[i]) <= limit2));
  }
  return stale;
}

// The work the forces of the state resist the map's displacements with, -F . d (J), of each of
// grains [begin, end), given to sink.add(double).
template <class Sink>
void add_affine_work(const Grains& g, const AffineMap& map, std::size_t begin, std::size_t end, Sink& sink) {
  for (std::size_t i = begin; i < end; ++i)
    sink.add(g.fixed(i) ? 0.0 : -dot(g.force[i], map.displacement(g.position[i])));
}

// Their sum over the sample's grains.
double affine_work(const Simulation& s, const AffineMap& map) {
  return deterministic_block_sum<Sum>(s.owned(), s.threaded_from, s.ranks(), [&](std::size_t begin, std::size_t end) {
           Sum sum;
           add_affine_work(s.grains, map, begin, end, sum);
           return sum;
         }).value;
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

void Simulation::set_affine(bool on) {
  if (on == box.affine) return;
  const double sign = on ? -1.0 : 1.0;
  for (std::size_t i = 0; i < grains.size(); ++i)
    if (!grains.fixed(i)) grains.velocity[i] += sign * box.stretch_velocity(grains.position[i]);
  box.affine = on;
}

void Simulation::relist() {
  if (halo) halo->relist(*this);
  else contacts_.relist(grains, list_bounds(), skin, material, threaded_from);
  report_ = {};
}

// One evaluation of the forces by a team of threads: every thread of the team calls share(), then
// one calls finish() after the team's region.
class Simulation::ForcePass {
 public:
  ForcePass(Simulation& s, double spring_dt, double kick_dt)
      : s_(s),
        constants_(ContactConstants::of(s.material, spring_dt)),
        spring_dt_(spring_dt),
        kick_dt_(kick_dt),
        walls_last_(s.force_terms.empty()),
        owned_(s.owned()),
        walls_(owned_.end - owned_.begin, omp_get_max_threads(), owned_.begin),
        stats_(static_cast<std::size_t>(omp_get_max_threads())) {
    s.contacts_.prepare_team(s.material.rolling(), omp_get_max_threads());
  }

  // This thread's grains: their contacts, then their walls and, walls being the last forces
  // (no force terms), each grain's damping and half kick as soon as it has them (a rank's own
  // grains only: the walls' totals count each grain once, and a ghost's motion comes from its owner).
  void share() {
    const int threads = omp_get_num_threads(), t = omp_get_thread_num();
    stats_[t].value = s_.contacts_.compute_share(s_.grains, constants_, s_.material.rolling(), threads, t);
    const GrainKick kick(s_.grains, s_.damping, kick_dt_);
    const auto finish = [&](std::size_t i) {
      if (walls_last_) kick.damp_and_half_kick(i);
    };
    walls_.add_range(t, s_.contacts_.thread_range(threads, t), [&](std::size_t begin, std::size_t end, auto& sink) {
      s_.box.add_contact_forces(s_.grains, s_.material.kn, s_.contacts_.wall_dashpots(), begin, end, sink, finish);
    });
  }

  // The walls' totals, the force terms, and then (with terms) the damping and half kick.
  ContactStats finish() {
    ContactStats total;
    for (const Stats& s : stats_) {
      total.touching += s.value.touching;
      total.max_overlap_ratio = std::max(total.max_overlap_ratio, s.value.max_overlap_ratio);
    }
    if (const Comm* ranks = s_.ranks()) {
      std::vector<ContactStats> every;
      s_.box.record(walls_.total(*ranks, total, every));
      total = {};
      for (const ContactStats& c : every) {
        total.touching += c.touching;
        total.max_overlap_ratio = std::max(total.max_overlap_ratio, c.max_overlap_ratio);
      }
    } else {
      s_.box.record(walls_.total());
    }
    if (walls_last_) return total;
    for (auto& term : s_.force_terms) term->add_forces(s_.grains, s_.box, s_.grains.force, s_.threaded_from, spring_dt_);
    const std::int64_t n = static_cast<std::int64_t>(s_.grains.size());
    const GrainKick kick(s_.grains, s_.damping, kick_dt_);
    team_region(n > static_cast<std::int64_t>(s_.threaded_from), [&] {
#pragma omp for schedule(static)
      for (std::int64_t i = 0; i < n; ++i) kick.damp_and_half_kick(static_cast<std::size_t>(i));
    });
    return total;
  }

  bool walls_last() const { return walls_last_; }

 private:
  struct alignas(64) Stats {  // a cache line per thread
    ContactStats value;
  };
  Simulation& s_;
  const ContactConstants constants_;
  const double spring_dt_, kick_dt_;
  const bool walls_last_;
  const GrainRange owned_;
  TeamBlockSums<WallSums, WallPush> walls_;
  std::vector<Stats> stats_;
};

ContactStats Simulation::evaluate_forces(double spring_dt, double kick_dt) {
  ForcePass pass(*this, spring_dt, kick_dt);
  team_region(grains.size() > threaded_from, [&] { pass.share(); });
  report_.contacts = pass.finish();
  return report_.contacts;
}

// The drift and the new forces by one team of threads (one parallel region; each thread's grains
// the same in every pass), the pairs relisted between them when a grain has left its skin.
std::optional<SampleResponse> Simulation::drift_and_forces(const AffineMap* map) {
  const std::size_t n = grains.size();
  const GrainRange owned_grains = owned();
  const std::size_t own = owned_grains.end - owned_grains.begin;
  ForcePass pass(*this, dt, dt);
  const auto work = [&](std::size_t begin, std::size_t end, auto& sink) {
    add_affine_work(grains, *map, begin, end, sink);
  };
  const int team = omp_get_max_threads();
  TeamBlockSums<Sum, double> work_before(map ? own : 0, team, owned_grains.begin),
      work_after(map ? own : 0, team, owned_grains.begin);
  // The sample's response in the same fixed blocks as sample_response: the same bits, while this
  // thread's grains and pairs are in its cache.
  TeamBlockSums<ResponseSums, ResponseSums> response(map ? own : 0, team, owned_grains.begin);
  bool stale = false;
  std::exception_ptr failed_exchange;  // an exception may not leave the region: thrown after it
  team_region(n > threaded_from, [&] {
    const int t = omp_get_thread_num();
    const GrainRange mine = contacts_.thread_range(omp_get_num_threads(), t);
    if (kick_and_drift(grains, dt, contacts_.list(), map, mine, owned_grains)) {
#pragma omp atomic write
      stale = true;
    }
    if (map) work_before.add_range(t, mine, work);
#pragma omp barrier
    if (halo) {
#pragma omp master
      {
        try {
          stale = halo->exchange(*this, stale);
        } catch (...) {  // out of memory for the ghosts: no thread reads them (stale)
          failed_exchange = std::current_exception();
          stale = true;
        }
      }
#pragma omp barrier
    }
    bool relist_first;
#pragma omp atomic read
    relist_first = stale;
    if (!relist_first) {
      pass.share();
      if (map && pass.walls_last()) work_after.add_range(t, mine, work);
      if (map) {
        // One buffer a thread and step (its member initialisers zero it), not one per block.
        ResponseBuffer buffer;
        response.add_range(t, mine, [&](std::size_t begin, std::size_t end, auto& sink) {
          add_grain_responses(*this, begin, end, buffer, sink);
        });
      }
    }
  });
  if (failed_exchange) std::rethrow_exception(failed_exchange);
  // The map's work by the trapezoid rule, as the walls' (advance()).
  if (map) wall_work += 0.5 * work_before.total(ranks()).value;
  if (stale) {
    relist();
    evaluate_forces(dt, dt);
  } else {
    report_.contacts = pass.finish();
  }
  report_.relisted = stale;
  if (!map) return std::nullopt;
  wall_work += 0.5 * (stale || !pass.walls_last() ? affine_work(*this, *map) : work_after.total(ranks()).value);
  if (stale) return std::nullopt;
  return per_volume(response.total(ranks()), box.volume());
}

StepReport Simulation::advance() {
  std::array<double, Box::kWalls> force_before{};
  for (int w = 0; w < Box::kWalls; ++w) force_before[w] = box.walls[w].force;
  // The walls move first (the drift reads no wall), so an affine step knows its map.
  const Bounds walls_before = box.bounds();
  const std::array<double, Box::kWalls> moves = box.advance(dt);
  const std::optional<AffineMap> map =
      box.affine ? std::optional<AffineMap>(std::in_place, walls_before, box.bounds()) : std::nullopt;
  const std::optional<SampleResponse> response = drift_and_forces(map ? &*map : nullptr);
  // The walls' work on the grains and the water (they push out, a wall moves in) by the trapezoid
  // rule: the force before the move alone undercounts a stiff push by k dx^2 / 2 every step, and
  // the servo's step-to-step moves on the boundary layer (k = Kw A^2 / V_L) made that several times
  // the energy stored in a liquefying shear, tripping the blow-up guard.
  for (int w = 0; w < Box::kWalls; ++w)
    wall_work += 0.5 * (force_before[w] + box.walls[w].force) * moves[w];
  if (box.cycle) box.follow_cycle(step + 1, dt);
  if (box.affine) {
    const SampleResponse sample = response ? *response : sample_response(*this);
    box.update_speeds(material.kn, dt, &sample);
  } else {
    box.update_speeds(material.kn, dt);
  }
  ++step;
  time += dt;
  return report_;
}

double Simulation::force_terms_omega2() const {
  double w2 = 0.0;
  for (const auto& term : force_terms) w2 += term->max_stiffness_over_mass(grains);
  return w2;
}

}  // namespace quicksand
