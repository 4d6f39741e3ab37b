#include "engine/parallel/domain.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace quicksand {

namespace {

// A grain as it travels between ranks.
struct GrainRecord {
  std::int64_t global, id;
  Vec3 position, velocity, angular_velocity, force, torque;
  double radius, inv_mass, inv_inertia;
};

// What a ghost takes from its owner after every drift.
struct Motion {
  Vec3 position, velocity, angular_velocity;
};

GrainRecord record_of(const Grains& g, std::size_t i, std::int64_t global) {
  return {global, g.id[i], g.position[i], g.velocity[i], g.angular_velocity[i], g.force[i], g.torque[i],
          g.radius[i], g.inv_mass[i], g.inv_inertia[i]};
}

void append(Grains& g, const GrainRecord& r) {
  g.id.push_back(r.id);
  g.position.push_back(r.position);
  g.velocity.push_back(r.velocity);
  g.angular_velocity.push_back(r.angular_velocity);
  g.force.push_back(r.force);
  g.torque.push_back(r.torque);
  g.radius.push_back(r.radius);
  g.inv_mass.push_back(r.inv_mass);
  g.inv_inertia.push_back(r.inv_inertia);
}

// A rank's load, block by block: the listed pairs (those whose first grain is in the block) and the
// grains, each counted as one, so that a region without contacts (a gas) is shared too. For the
// grains [first, last) (first at a block boundary) of a list's own_begin.
std::vector<std::int64_t> load_by_block(std::span<const std::int32_t> own_begin, std::size_t first, std::size_t last) {
  std::vector<std::int64_t> load;
  for (std::size_t b = first; b < last; b += kReductionBlock) {
    const std::size_t end = std::min(b + kReductionBlock, last);
    load.push_back(own_begin[end] - own_begin[b] + static_cast<std::int64_t>(end - b));
  }
  return load;
}

// Rank k's grains start at the block boundary nearest k / K of the load (a rank owns whole
// reduction blocks; with fewer blocks than ranks some own none).
std::vector<std::size_t> split(const std::vector<std::int64_t>& block_load, int ranks, std::size_t n) {
  std::vector<std::int64_t> before(block_load.size() + 1, 0);  // the load of the blocks before block b
  for (std::size_t b = 0; b < block_load.size(); ++b) before[b + 1] = before[b] + block_load[b];
  std::vector<std::size_t> starts(static_cast<std::size_t>(ranks) + 1, n);
  starts[0] = 0;
  std::size_t b = 0;
  for (int k = 1; k < ranks; ++k) {
    const std::int64_t target = before.back() * k / ranks;
    while (b + 1 < before.size() && std::abs(before[b + 1] - target) <= std::abs(before[b] - target)) ++b;
    starts[k] = std::min(b * kReductionBlock, n);
  }
  return starts;
}

// Each rank's load under `starts`.
std::vector<std::int64_t> load_by_rank(const std::vector<std::int64_t>& block_load, const std::vector<std::size_t>& starts) {
  std::vector<std::int64_t> load(starts.size() - 1, 0);
  for (std::size_t r = 0; r + 1 < starts.size(); ++r)
    for (std::size_t b = starts[r] / kReductionBlock; b * kReductionBlock < starts[r + 1]; ++b) load[r] += block_load[b];
  return load;
}

struct Extent {
  Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  Vec3 hi = -1.0 * lo;
  // Squared distance from x to the box (0 inside; infinite for an empty one).
  double distance2(const Vec3& x) const {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      if (!(lo[a] <= hi[a])) return std::numeric_limits<double>::infinity();
      const double d = std::max({lo[a] - x[a], 0.0, x[a] - hi[a]});
      d2 += d * d;
    }
    return d2;
  }
};

}  // namespace

Domain::Domain(const Simulation& whole, const Comm& ranks, std::vector<std::size_t> starts)
    : ranks_(ranks), starts_(std::move(starts)) {
  const PoreWaterTerm* water = find_pore_water(whole);
  if (whole.force_terms.size() > (water ? 1u : 0u))
    throw std::invalid_argument("force terms other than the pore water run on one rank only");
  const std::size_t n = whole.grains.size();
  if (starts_.empty()) starts_ = split(load_by_block(whole.contacts().list().own_begin(), 0, n), ranks.size(), n);
  const bool cuts = starts_.size() == static_cast<std::size_t>(ranks.size()) + 1 && starts_.front() == 0 &&
                    starts_.back() == n && std::is_sorted(starts_.begin(), starts_.end()) &&
                    std::all_of(starts_.begin(), starts_.end(), [&](std::size_t k) { return k % kReductionBlock == 0 || k == n; });
  if (!cuts)
    throw std::invalid_argument("domain: the cuts must be " + std::to_string(ranks.size() + 1) +
                                " ascending grain indices from 0 to " + std::to_string(n) + ", each a multiple of " +
                                std::to_string(kReductionBlock) + " or " + std::to_string(n));
  const double r_max = whole.grains.size() ? *std::max_element(whole.grains.radius.begin(), whole.grains.radius.end()) : 0.0;
  reach_ = r_max + whole.skin;

  local_.box = whole.box;
  local_.material = whole.material;
  local_.dt = whole.dt;
  local_.skin = whole.skin;
  local_.step = whole.step;
  local_.time = whole.time;
  local_.wall_work = whole.wall_work;
  local_.damping = whole.damping;
  local_.threaded_from = whole.threaded_from;
  local_.contacts().use_kernel_level(whole.contacts().kernel_level());
  local_.halo = this;
  // Own grains with their forces (the first half kick needs them), then the ghosts around them.
  take_own(local_, whole.grains);
  if (water) share_pore_water(*water);
  take_ghosts(local_);
  if (pore_) pore_->relocate_share(global_, {owned_.begin, owned_.end});
  list_contacts(local_, whole.contacts().records(whole.grains));
}

// A part goes to the rank owning its lowest grain (`from`: the whole term, or the share this
// rank held under the cuts before). The share reads grains of other ranks (its
// parts' corners, its faces' other corners): those ranks learn which, and send them as ghosts.
void Domain::share_pore_water(const PoreWaterTerm& from) {
  const pore::PoreMesh& mesh = from.constraint().mesh();
  const auto rank_of = [&](std::int64_t g) {
    return static_cast<int>(std::upper_bound(starts_.begin(), starts_.end(), static_cast<std::size_t>(g)) - starts_.begin()) - 1;
  };
  std::vector<std::int32_t> lowest(static_cast<std::size_t>(mesh.n_parts), std::numeric_limits<std::int32_t>::max());
  for (std::size_t c = 0; c < mesh.cells.size(); ++c)
    for (const std::int32_t g : mesh.cells[c]) lowest[mesh.part[c]] = std::min(lowest[mesh.part[c]], g);
  const int ranks = ranks_.size(), me = ranks_.rank();
  parts_by_rank_.clear();
  my_parts_.clear();
  for (int r = 0; r < ranks; ++r)
    for (std::int32_t p = 0; p < mesh.n_parts; ++p)
      if (rank_of(lowest[p]) == r) {
        parts_by_rank_.push_back(p);
        if (r == me) my_parts_.push_back(p);
      }
  const auto first = starts_[me], last = starts_[me + 1];
  std::unique_ptr<PoreWaterTerm> share = from.share(my_parts_, first, last, [this](std::span<double> v, std::span<double> u) {
    gather_parts(v, u);
  });

  std::vector<std::vector<std::int32_t>> needed(static_cast<std::size_t>(ranks));
  for (const std::int32_t g : share->constraint().grains_read())
    if (static_cast<std::size_t>(g) < first || static_cast<std::size_t>(g) >= last) needed[rank_of(g)].push_back(g);
  std::vector<std::vector<std::byte>> out(static_cast<std::size_t>(ranks));
  for (int r = 0; r < ranks; ++r) {
    const auto bytes = as_bytes_of(needed[r]);
    out[r].assign(bytes.begin(), bytes.end());
  }
  const std::vector<std::vector<std::byte>> in = ranks_.exchange(out);
  wanted_.assign(static_cast<std::size_t>(ranks), std::vector<char>(last - first, 0));
  for (int r = 0; r < ranks; ++r)
    for (const std::int32_t g : values_of<std::int32_t>(in[r])) wanted_[r][static_cast<std::size_t>(g) - first] = 1;
  pore_ = share.get();
  local_.force_terms.clear();  // the only term: the share it replaces goes
  local_.force_terms.push_back(std::move(share));
}

// Each rank's parts' volumes and pressures, in rank order, into every rank's.
void Domain::gather_parts(std::span<double> volume, std::span<double> pressure) const {
  std::vector<double> mine;
  mine.reserve(2 * my_parts_.size());
  for (const std::int32_t p : my_parts_) mine.insert(mine.end(), {volume[p], pressure[p]});
  const std::vector<double> all = all_gather(ranks_, mine);
  if (all.size() != 2 * parts_by_rank_.size())
    throw std::logic_error("domain: the ranks sent " + std::to_string(all.size() / 2) + " parts' volumes, expected " +
                           std::to_string(parts_by_rank_.size()));
  for (std::size_t k = 0; k < parts_by_rank_.size(); ++k) {
    volume[parts_by_rank_[k]] = all[2 * k];
    pressure[parts_by_rank_[k]] = all[2 * k + 1];
  }
}

// The grains this rank owns under starts_, of the whole sample's, and nothing else yet.
void Domain::take_own(Simulation& s, const Grains& whole) {
  const auto me = static_cast<std::size_t>(ranks_.rank());
  s.grains = Grains{};
  global_.clear();
  for (std::size_t i = starts_[me]; i < starts_[me + 1]; ++i) {
    append(s.grains, record_of(whole, i, static_cast<std::int64_t>(i)));
    global_.push_back(static_cast<std::int64_t>(i));
  }
  owned_ = {0, s.grains.size()};
}

// This rank's own grains stay; each other rank sends those of its own within reach_ of this
// rank's own grains' bounding box (as it stands now), in global order.
void Domain::take_ghosts(Simulation& s) {
  const int ranks = ranks_.size(), me = ranks_.rank();
  Extent mine;
  for (std::size_t i = owned_.begin; i < owned_.end; ++i)
    for (int a = 0; a < 3; ++a) {
      mine.lo[a] = std::min(mine.lo[a], s.grains.position[i][a]);
      mine.hi[a] = std::max(mine.hi[a], s.grains.position[i][a]);
    }
  const std::vector<Extent> extents = all_gather(ranks_, std::vector<Extent>{mine});
  std::vector<std::vector<std::byte>> out(static_cast<std::size_t>(ranks));
  std::vector<std::vector<std::int32_t>> sent(static_cast<std::size_t>(ranks));  // from the first own grain
  for (int r = 0; r < ranks; ++r) {
    if (r == me) continue;
    std::vector<GrainRecord> records;
    for (std::size_t i = owned_.begin; i < owned_.end; ++i) {
      const double reach = s.grains.radius[i] + reach_;
      if (!(extents[r].distance2(s.grains.position[i]) <= reach * reach) && !wanted(r, i - owned_.begin)) continue;
      records.push_back(record_of(s.grains, i, global_[i]));
      records.back().force = records.back().torque = Vec3{};  // a ghost's are never read
      sent[r].push_back(static_cast<std::int32_t>(i - owned_.begin));
    }
    const auto bytes = as_bytes_of(records);
    out[r].assign(bytes.begin(), bytes.end());
  }
  const std::vector<std::vector<std::byte>> in = ranks_.exchange(out);

  // Ranks own ascending runs of the global order: the lower ranks' ghosts, the own grains, the
  // higher ranks' ghosts is that order.
  Grains g;
  std::vector<std::int64_t> global;
  receive_.assign(static_cast<std::size_t>(ranks), {});
  auto take = [&](int r) {
    for (const GrainRecord& rec : values_of<GrainRecord>(in[r])) {
      receive_[r].push_back(static_cast<std::int32_t>(g.size()));
      append(g, rec);
      global.push_back(rec.global);
    }
  };
  for (int r = 0; r < me; ++r) take(r);
  const std::size_t begin = g.size();
  for (std::size_t i = owned_.begin; i < owned_.end; ++i) {
    append(g, record_of(s.grains, i, global_[i]));
    global.push_back(global_[i]);
  }
  owned_ = {begin, g.size()};
  for (int r = me + 1; r < ranks; ++r) take(r);
  s.grains = std::move(g);
  global_ = std::move(global);
  send_ = std::move(sent);
  for (auto& list : send_)
    for (std::int32_t& i : list) i += static_cast<std::int32_t>(owned_.begin);
}

void relist_with_springs(Simulation& s, const std::vector<SpringRecord>& springs, GrainRange kept) {
  const KernelLevel level = s.contacts().kernel_level();
  s.contacts() = Contacts{};  // no merge: the old list's indices are not these grains'
  s.contacts().use_kernel_level(level);
  s.contacts().relist(s.grains, s.list_bounds(), s.skin, s.material, s.threaded_from, kept);
  std::unordered_map<std::int64_t, std::size_t> here;
  for (std::size_t i = 0; i < s.grains.size(); ++i) here.emplace(s.grains.id[i], i);
  const auto is_kept = [&](std::size_t i) { return i >= kept.begin && i < kept.end; };
  std::vector<SpringRecord> held;
  for (const SpringRecord& r : springs) {
    const auto a = here.find(r.id_i), b = here.find(r.id_j);
    if (a != here.end() && b != here.end() && (is_kept(a->second) || is_kept(b->second))) held.push_back(r);
  }
  s.contacts().restore(s.grains, held);
}

void Domain::list_contacts(Simulation& s, const std::vector<SpringRecord>& springs) {
  relist_with_springs(s, springs, owned_);
  s.contacts().count_pairs_of(owned_);
}

void Domain::relist(Simulation& s) {
  if (!rebalance(s)) renew(s, nullptr);
}

// The pore share is taken from the new whole term before the ghosts are chosen: its parts' corners
// and its faces' grains are ghosts too. Relisting here, off the one process's relist steps, changes
// no bit (a restart relists too): the same touching pairs, summed in the same order.
void Domain::replace_pore_water(const PoreWaterTerm& whole) { renew(local_, &whole); }

// The own grains stay; their ghosts and list anew, with every spring, and with `water` the pore
// share taken anew from it.
void Domain::renew(Simulation& s, const PoreWaterTerm* water) {
  const std::vector<SpringRecord> springs = s.contacts().records(s.grains);
  if (water) share_pore_water(*water);
  take_ghosts(s);
  if (pore_) pore_->relocate_share(global_, {owned_.begin, owned_.end});
  list_contacts(s, springs);
}

// When the largest rank's load exceeds the mean by kImbalance and the cuts at the blocks nearest an
// even share would lower it, the grains go to their new owners (the whole sample through every
// rank, at a relist: rare) with their springs, and the ghosts and lists are made anew. Which rank
// owns a grain changes no bit.
bool Domain::rebalance(Simulation& s) {
  const std::vector<std::int64_t> blocks =
      all_gather(ranks_, load_by_block(s.contacts().list().own_begin(), owned_.begin, owned_.end));
  const std::vector<std::int64_t> now = load_by_rank(blocks, starts_);
  const std::int64_t total = std::accumulate(now.begin(), now.end(), std::int64_t{0});
  const std::int64_t largest = *std::max_element(now.begin(), now.end());
  if (!(static_cast<double>(largest) * static_cast<double>(now.size()) > (1.0 + kImbalance) * static_cast<double>(total)))
    return false;
  std::vector<std::size_t> starts = split(blocks, ranks_.size(), starts_.back());
  const std::vector<std::int64_t> then = load_by_rank(blocks, starts);
  if (*std::max_element(then.begin(), then.end()) >= largest) return false;

  const Grains whole = gather_grains();
  const std::vector<SpringRecord> springs = gather_springs();
  starts_ = std::move(starts);
  take_own(s, whole);
  if (pore_) share_pore_water(*pore_);
  take_ghosts(s);
  if (pore_) pore_->relocate_share(global_, {owned_.begin, owned_.end});
  list_contacts(s, springs);
  ++rebalances_;
  return true;
}

template <class T, class Value, class Take>
void Domain::to_ghosts(Value value, Take take) const {
  std::vector<std::vector<std::byte>> out(send_.size());
  for (std::size_t r = 0; r < send_.size(); ++r) {
    std::vector<T> mine;
    mine.reserve(send_[r].size());
    for (const std::int32_t i : send_[r]) mine.push_back(value(i));
    const auto bytes = as_bytes_of(mine);
    out[r].assign(bytes.begin(), bytes.end());
  }
  std::vector<std::size_t> expected(receive_.size());
  for (std::size_t r = 0; r < receive_.size(); ++r) expected[r] = receive_[r].size() * sizeof(T);
  const std::vector<std::vector<std::byte>> in = ranks_.exchange(out, expected);
  for (std::size_t r = 0; r < receive_.size(); ++r) {
    const std::vector<T> theirs = values_of<T>(in[r]);
    if (theirs.size() != receive_[r].size())
      throw std::logic_error("domain: rank " + std::to_string(r) + " sent " + std::to_string(theirs.size()) +
                             " ghosts' values, expected " + std::to_string(receive_[r].size()));
    for (std::size_t k = 0; k < theirs.size(); ++k) take(receive_[r][k], theirs[k]);
  }
}

bool Domain::exchange(Simulation& s, bool stale) {
  Grains& g = s.grains;
  to_ghosts<Motion>([&](std::int32_t i) { return Motion{g.position[i], g.velocity[i], g.angular_velocity[i]}; },
                    [&](std::int32_t i, const Motion& m) {
                      g.position[i] = m.position;
                      g.velocity[i] = m.velocity;
                      g.angular_velocity[i] = m.angular_velocity;
                    });
  return ranks_.any(stale);
}

void Domain::fill_ghosts(std::vector<int>& values) const {
  to_ghosts<int>([&](std::int32_t i) { return values[static_cast<std::size_t>(i)]; },
                 [&](std::int32_t i, int value) { values[static_cast<std::size_t>(i)] = value; });
}

Grains Domain::gather_grains() const { return gather_own(local_.grains, owned_); }

Grains Domain::gather_own(const Grains& g, GrainRange own) const {
  std::vector<GrainRecord> mine;
  for (std::size_t i = own.begin; i < own.end; ++i) mine.push_back(record_of(g, i, 0));
  Grains whole;
  for (const GrainRecord& r : all_gather(ranks_, mine)) append(whole, r);
  return whole;
}

SavedState Domain::gather_saved(const SavedState& share, GrainRange owned) const {
  SavedState whole = share;
  whole.grains = gather_own(share.grains, owned);
  whole.springs = all_gather(ranks_, own_springs(share.springs, share.grains, owned));
  return whole;
}

SavedState Domain::own_part(SavedState share, GrainRange owned) {
  Grains own;
  for (std::size_t i = owned.begin; i < owned.end; ++i) append(own, record_of(share.grains, i, 0));
  share.springs = own_springs(share.springs, share.grains, owned);
  share.grains = std::move(own);
  return share;
}

std::vector<SpringRecord> Domain::gather_springs() const {
  return all_gather(ranks_, own_springs(local_.contacts().records(local_.grains), local_.grains, owned_));
}

// Each pair once: by the rank that owns its first grain, from its list's records (in list order),
// so the ranks' in rank order are the pairs in the global order.
std::vector<SpringRecord> Domain::own_springs(const std::vector<SpringRecord>& records, const Grains& g,
                                             GrainRange own) {
  std::unordered_map<std::int64_t, std::size_t> local;
  for (std::size_t i = 0; i < g.size(); ++i) local.emplace(g.id[i], i);
  std::vector<SpringRecord> mine;
  for (const SpringRecord& r : records) {
    const std::size_t i = local.at(r.id_i);
    if (i >= own.begin && i < own.end) mine.push_back(r);
  }
  return mine;
}

}  // namespace quicksand
