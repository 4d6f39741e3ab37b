#include "engine/core/measure.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "engine/core/contact_geometry.hpp"
#include "engine/core/reduce.hpp"

namespace quicksand {
namespace {

struct Sum3 {
  Vec3 v;
  Sum3& operator+=(const Sum3& o) {
    v += o.v;
    return *this;
  }
};

// A 3x3 sum element by element (as Eigen's += adds), trivially copyable: its blocks travel
// between ranks as bytes, so a rank's share sums the whole sample's tensor.
struct Tensor {
  std::array<double, 9> m{};  // row by row
  Tensor& operator+=(const Tensor& o) {
    for (std::size_t k = 0; k < m.size(); ++k) m[k] += o.m[k];
    return *this;
  }
  Tensor& operator-=(const Tensor& o) {
    for (std::size_t k = 0; k < m.size(); ++k) m[k] -= o.m[k];
    return *this;
  }
  Eigen::Matrix3d matrix() const {
    Eigen::Matrix3d out;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out(r, c) = m[static_cast<std::size_t>(3 * r + c)];
    return out;
  }
};

Tensor outer(const Vec3& a, const Vec3& b) {
  Tensor t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t.m[static_cast<std::size_t>(3 * r + c)] = a[r] * b[c];
  return t;
}

// Sums term(i) over the sample's grains: a distributed run's share sums its own and gathers the
// ranks' blocks (the whole sample's sum, to the bit, on every rank), for the sums whose blocks
// travel as bytes; the others (the windows' 27 Eigen tensors) are measured on the whole sample only.
template <class T, class Term>
T grain_sum(const Simulation& s, Term&& term) {
  if constexpr (std::is_trivially_copyable_v<T>) {
    return deterministic_sum<T>(s.owned(), s.threaded_from, s.ranks(), std::forward<Term>(term));
  } else {
    if (s.ranks()) throw std::logic_error("measure: a tensor sum over a rank's share (measure the whole sample)");
    return deterministic_sum<T>(s.grains.size(), s.threaded_from, std::forward<Term>(term));
  }
}

// Sums term(p) over the listed pairs grain by grain (each grain's own pairs in (i, j) order, in
// blocks of grains), so the bits depend on the touching pairs alone and not on which others the
// list holds: a continued run, whose list was built at another step, measures what the
// uninterrupted run measures, and a rank's share (which lists every pair of its own grains) the
// whole sample's. Terms of pairs not touching must be zero.
template <class T, class Term>
T pair_sum(const Simulation& s, Term&& term) {
  const auto own = s.contacts().list().own_begin();
  if (own.size() != s.grains.size() + 1) return T{};  // not listed yet
  return grain_sum<T>(s, [&](std::size_t i) {
    T sum{};
    for (auto p = own[i]; p < own[i + 1]; ++p) sum += term(static_cast<std::size_t>(p));
    return sum;
  });
}

double kinetic_energy(const Grains& g, std::size_t i) {
  if (g.fixed(i)) return 0.0;
  return 0.5 * (norm2(g.velocity[i]) / g.inv_mass[i] + norm2(g.angular_velocity[i]) / g.inv_inertia[i]);
}

}  // namespace

Energies energies(const Simulation& s) {
  const Grains& g = s.grains;
  Energies e;
  e.kinetic = grain_sum<double>(s, [&](std::size_t i) { return kinetic_energy(g, i); });
  const Material& m = s.material;
  e.contact = pair_sum<double>(s, [&](std::size_t p) {
    const PairContact c = pair_contact(s, p);
    if (!c.touching) return 0.0;
    const auto rolling = s.contacts().rolling_springs();
    double roll = 0.0;
    if (!rolling.empty()) {
      // The spring grows with R_e (w_i - w_j) x n but its torques act through each grain's own
      // radius (Eq. 9), so they do R_mean / R_e times the spring's work: the energy stored is
      // that much more than 1/2 beta kt xi_r^2 (exact for equal radii, where no energy exists
      // otherwise; docs/physics.md section 1).
      const double ri = g.radius[s.contacts().first()[p]], rj = g.radius[s.contacts().second()[p]];
      const double mean_over_effective = 0.5 * (ri + rj) * (ri + rj) / (ri * rj);
      roll = mean_over_effective * m.rolling_stiffness * m.kt * norm2(rolling[p]);
    }
    return 0.5 * (m.kn * c.overlap * c.overlap + m.kt * norm2(s.contacts().tangential_springs()[p]) +
                  roll);
  });
  e.wall = s.box.elastic_energy(g, m, s.owned(), s.ranks());
  for (const auto& term : s.force_terms) e.force_terms += term->energy();
  return e;
}

Vec3 linear_momentum(const Grains& g) {
  return deterministic_sum<Sum3>(g.size(), [&](std::size_t i) {
           return Sum3{g.fixed(i) ? Vec3{} : (1.0 / g.inv_mass[i]) * g.velocity[i]};
         }).v;
}

Vec3 angular_momentum(const Grains& g) {
  return deterministic_sum<Sum3>(g.size(), [&](std::size_t i) {
           if (g.fixed(i)) return Sum3{};
           return Sum3{(1.0 / g.inv_mass[i]) * cross(g.position[i], g.velocity[i]) +
                       (1.0 / g.inv_inertia[i]) * g.angular_velocity[i]};
         }).v;
}

Eigen::Matrix3d contact_stress(const Simulation& s, bool with_walls) {
  Tensor sum = pair_sum<Tensor>(s, [&](std::size_t p) {
    const PairContact c = pair_contact(s, p);
    return c.touching ? outer(c.force(), c.branch) : Tensor{};
  });
  if (with_walls) {
    sum += grain_sum<Tensor>(s, [&](std::size_t i) {
      Tensor t;
      for_each_wall_contact(s, i, [&](const WallContact& c) {
        t += outer((s.material.kn * c.overlap) * c.normal, c.gap * c.normal);
      });
      return t;
    });
  }
  const Eigen::Matrix3d sigma = sum.matrix() / s.box.volume();
  return 0.5 * (sigma + sigma.transpose());
}

bool Region::contains(const Vec3& x) const {
  if (shape == Shape::sphere) return norm2(x - centre) <= radius * radius;
  return x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
}

double Region::volume() const {
  if (shape == Shape::sphere) return 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  return (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
}

Eigen::Matrix3d contact_stress(const Simulation& s, const Region& region) {
  const Tensor sum = pair_sum<Tensor>(s, [&](std::size_t p) {
    const PairContact c = pair_contact(s, p);
    if (!c.touching) return Tensor{};
    return region.contains(contact_point(s, p, c.branch)) ? outer(c.force(), c.branch) : Tensor{};
  });
  const Eigen::Matrix3d sigma = sum.matrix() / region.volume();
  return 0.5 * (sigma + sigma.transpose());
}

Eigen::Matrix3d boundary_stress(const Simulation& s) {
  const Bounds b = s.box.bounds();
  const Vec3 centre = 0.5 * (b.lo + b.hi);
  const Tensor sum =
      deterministic_sum<Tensor>(s.grains.size(), s.threaded_from, [&](std::size_t i) {
        Tensor t;
        for_each_wall_contact(s, i, [&](const WallContact& c) {
          const Vec3 on_grain = -(s.material.kn * c.overlap) * c.normal;
          t -= outer(s.grains.position[i] + c.gap * c.normal - centre, on_grain);
        });
        return t;
      });
  const Eigen::Matrix3d sigma = sum.matrix() / s.box.volume();
  return 0.5 * (sigma + sigma.transpose());
}

namespace {

// 27 stress sums, one a window.
struct WindowTensors {
  std::array<Eigen::Matrix3d, 27> m;
  WindowTensors() { m.fill(Eigen::Matrix3d::Zero()); }
  WindowTensors& operator+=(const WindowTensors& o) {
    for (std::size_t k = 0; k < m.size(); ++k) m[k] += o.m[k];
    return *this;
  }
};

double mean_pressure(const Eigen::Matrix3d& sigma) { return sigma.trace() / 3.0; }

}  // namespace

Homogeneity homogeneity(const Simulation& s) {
  Homogeneity h;
  h.whole = mean_pressure(contact_stress(s, true));
  const Bounds b = s.box.bounds();
  const Vec3 centre = 0.5 * (b.lo + b.hi), half = 0.25 * (b.hi - b.lo);
  h.centre = mean_pressure(contact_stress(s, Region::box(centre - half, centre + half)));

  const double r_max = s.grains.size() ? *std::max_element(s.grains.radius.begin(), s.grains.radius.end()) : 0;
  Vec3 lo = b.lo, size;
  for (int a = 0; a < 3; ++a) {
    lo[a] += 2.0 * r_max;
    size[a] = (b.hi[a] - b.lo[a] - 4.0 * r_max) / 3.0;
  }
  // Each contact point falls in at most one window: the windows tile the inset box, half-open.
  auto window_of = [&](const Vec3& x) {
    int k[3];
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor((x[a] - lo[a]) / size[a]);
      if (!(f >= 0.0 && f < 3.0)) return -1;
      k[a] = static_cast<int>(f);
    }
    return k[0] + 3 * (k[1] + 3 * k[2]);
  };
  const WindowTensors sums = pair_sum<WindowTensors>(s, [&](std::size_t p) {
    WindowTensors t;
    const PairContact c = pair_contact(s, p);
    if (!c.touching) return t;
    const int w = window_of(contact_point(s, p, c.branch));
    if (w >= 0) t.m[static_cast<std::size_t>(w)] = outer(c.force(), c.branch).matrix();
    return t;
  });
  // A box narrower than two largest diameters has no inner windows.
  const double volume = size.x > 0.0 && size.y > 0.0 && size.z > 0.0 ? size.x * size.y * size.z
                                                                     : std::numeric_limits<double>::quiet_NaN();
  double inside = 0.0;
  for (std::size_t k = 0; k < h.windows.size(); ++k) {
    inside += mean_pressure(sums.m[k]);
    h.windows[k] = mean_pressure(sums.m[k]) / volume;
  }
  h.band = (h.whole * s.box.volume() - inside) / (s.box.volume() - 27.0 * volume);
  return h;
}

double Homogeneity::window_mean() const {
  double sum = 0.0;
  for (double p : windows) sum += p;
  return sum / static_cast<double>(windows.size());
}

double Homogeneity::window_spread() const {
  const double mean = window_mean();
  double sum2 = 0.0;
  for (double p : windows) sum2 += (p - mean) * (p - mean);
  return std::sqrt(sum2 / static_cast<double>(windows.size())) / mean;
}

double Homogeneity::window_min() const { return *std::min_element(windows.begin(), windows.end()); }
double Homogeneity::window_max() const { return *std::max_element(windows.begin(), windows.end()); }

ContactCounts contact_counts(const Simulation& s) {
  const Grains& g = s.grains;
  ContactCounts n{std::vector<int>(g.size(), 0), std::vector<int>(g.size(), 0)};
  for (std::size_t p = 0; p < s.contacts().listed(); ++p) {
    if (!pair_contact(s, p).touching) continue;
    ++n.grains[s.contacts().first()[p]];
    ++n.grains[s.contacts().second()[p]];
  }
  for (std::size_t i = 0; i < g.size(); ++i)
    for_each_wall_contact(s, i, [&](const WallContact&) { ++n.walls[i]; });
  return n;
}

namespace {

bool is_rattler(int contacts) { return contacts < 2; }  // wall contacts counted

}  // namespace

std::vector<bool> rattlers(const ContactCounts& n) {
  std::vector<bool> out(n.grains.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = is_rattler(n.grains[i] + n.walls[i]);
  return out;
}

double skeleton_kinetic_energy(const Simulation& s) {
  const std::vector<bool> rattler = rattlers(contact_counts(s));
  return grain_sum<double>(s, [&](std::size_t i) { return rattler[i] ? 0.0 : kinetic_energy(s.grains, i); });
}

MobilisedContacts mobilised_contacts(const Simulation& s) {
  const Material& m = s.material;
  const double rolling_kt = m.rolling_stiffness * m.kt;
  MobilisedContacts out;
  for (std::size_t p = 0; p < s.contacts().listed(); ++p) {
    const PairContact c = pair_contact(s, p);
    if (!c.touching) continue;
    const double fn = norm(c.normal_force);
    const bool slides = at_cap(norm(c.friction_force), m.mu * fn);
    const bool rolls = m.rolling() && at_cap(rolling_kt * norm(s.contacts().rolling_springs()[p]),
                                             m.rolling_friction * m.mu * fn);
    ++out.contacts;
    out.sliding += slides;
    out.rolling += rolls;
    out.either += slides || rolls;
  }
  return out;
}

Coordination coordination(const Simulation& s) {
  const ContactCounts n = contact_counts(s);
  // A rank's own grains have every contact listed; a ghost's count comes from its owner.
  std::vector<int> total(n.grains.size());
  for (std::size_t i = 0; i < total.size(); ++i) total[i] = n.grains[i] + n.walls[i];
  if (s.halo) s.halo->fill_ghosts(total);
  const auto rattler = [&](std::size_t i) { return is_rattler(total[i]); };  // a ghost's too
  const GrainRange own = s.owned();
  // Integer counts over the own grains, summed over the ranks: the same on any number of them.
  struct Counts {
    std::int64_t grains = 0, rattlers = 0, ends = 0, kept = 0;  // ends: of contacts, each twice
  } c;
  c.grains = static_cast<std::int64_t>(own.end - own.begin);
  for (std::size_t i = own.begin; i < own.end; ++i) {
    c.rattlers += rattler(i);
    c.ends += n.grains[i];
  }
  // Every pair once, under its first grain (own_begin), whose owner counts it.
  const auto pairs_of = s.contacts().list().own_begin();
  const auto second = s.contacts().second();
  if (pairs_of.size() == total.size() + 1) {
    for (std::size_t i = own.begin; i < own.end; ++i)
      for (auto p = pairs_of[i]; p < pairs_of[i + 1]; ++p)
        c.kept += !rattler(i) && !rattler(static_cast<std::size_t>(second[p])) &&
                  pair_contact(s, static_cast<std::size_t>(p)).touching;
  }
  if (const Comm* ranks = s.ranks()) {
    Counts sum;
    for (const Counts& r : all_gather(*ranks, std::vector<Counts>{c})) {
      sum.grains += r.grains;
      sum.rattlers += r.rattlers;
      sum.ends += r.ends;
      sum.kept += r.kept;
    }
    c = sum;
  }
  Coordination out;
  if (c.grains == 0) return out;
  out.rattlers = static_cast<std::size_t>(c.rattlers);
  out.cn = static_cast<double>(c.ends) / static_cast<double>(c.grains);
  const std::int64_t rest = c.grains - c.rattlers;
  out.cn_mech = rest ? 2.0 * static_cast<double>(c.kept) / static_cast<double>(rest) : 0.0;
  return out;
}

Eigen::Matrix3d wall_stress(const Box& box) {
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  for (int a = 0; a < 3; ++a)
    sigma(a, a) = 0.5 * (box.stress(2 * a) + box.stress(2 * a + 1));
  return sigma;
}

double max_overlap_ratio(const Simulation& s) {
  const Grains& g = s.grains;
  double largest = 0.0;
  for (std::size_t p = 0; p < s.contacts().listed(); ++p) {
    const PairContact c = pair_contact(s, p);
    if (!c.touching) continue;
    const double smaller = std::min(g.radius[s.contacts().first()[p]], g.radius[s.contacts().second()[p]]);
    largest = std::max(largest, c.overlap / smaller);
  }
  // A rank lists every pair of its own grains: the largest over the ranks is the sample's.
  return s.ranks() ? s.ranks()->max(largest) : largest;
}

double unbalanced_force_ratio(const Simulation& s) {
  const Grains& g = s.grains;
  struct Mean {
    double sum = 0.0;
    std::int64_t count = 0;
    Mean& operator+=(const Mean& o) {
      sum += o.sum;
      count += o.count;
      return *this;
    }
  };
  const Mean resultant = grain_sum<Mean>(s, [&](std::size_t i) {
    return g.fixed(i) ? Mean{} : Mean{norm(g.force[i]), 1};
  });
  const Mean contact = pair_sum<Mean>(s, [&](std::size_t p) {
    const PairContact c = pair_contact(s, p);
    return c.touching ? Mean{norm(c.force()), 1} : Mean{};
  });
  if (contact.count == 0 || resultant.count == 0) return std::numeric_limits<double>::infinity();
  return (resultant.sum / resultant.count) / (contact.sum / contact.count);
}

StressInvariants invariants(const Eigen::Matrix3d& sigma) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(sigma, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d s = es.eigenvalues();
  const double p = s.sum() / 3.0;
  const double q = std::sqrt(0.5 * ((s(0) - s(1)) * (s(0) - s(1)) + (s(1) - s(2)) * (s(1) - s(2)) +
                                    (s(2) - s(0)) * (s(2) - s(0))));
  return {p, q};
}

}  // namespace quicksand
