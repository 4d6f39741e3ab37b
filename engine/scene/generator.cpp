#include "engine/scene/generator.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace quicksand {

std::vector<double> draw_radii(std::int64_t count, double r_min, double r_max, Rng& rng) {
  std::vector<double> r(static_cast<std::size_t>(count));
  for (double& x : r) x = rng.uniform(r_min, r_max);
  return r;
}

namespace {

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

double normal_quantile(double p) {  // by bisection: 60 halvings of [-10, 10] reach round-off
  double lo = -10.0, hi = 10.0;
  for (int k = 0; k < 60; ++k) (normal_cdf(0.5 * (lo + hi)) < p ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

}  // namespace

Grading Grading::lognormal(double d50, double cu) {
  constexpr double kTail = 0.01;  // the mass left out below D1 and above D99
  auto kept = [&](double f) { return normal_quantile(kTail + (1.0 - 2.0 * kTail) * f); };
  const double sigma = std::log(cu) / (kept(0.6) - kept(0.1));  // of ln d, by mass
  const double z_lo = normal_quantile(kTail);
  Grading g;
  constexpr int kPoints = 49;
  for (int k = 0; k < kPoints; ++k) {
    const double z = z_lo + (-2.0 * z_lo) * k / (kPoints - 1);
    g.diameter.push_back(d50 * std::exp(sigma * z));
    g.passing.push_back(k == 0 ? 0.0 : k == kPoints - 1 ? 1.0 : (normal_cdf(z) - kTail) / (1.0 - 2.0 * kTail));
  }
  return g;
}

double Grading::diameter_passing(double fraction) const {
  const auto at = std::lower_bound(passing.begin(), passing.end(), fraction);
  if (at == passing.begin()) return diameter.front();
  if (at == passing.end()) return diameter.back();
  const std::size_t k = static_cast<std::size_t>(at - passing.begin());
  const double t = (fraction - passing[k - 1]) / (passing[k] - passing[k - 1]);
  return std::exp(std::log(diameter[k - 1]) + t * (std::log(diameter[k]) - std::log(diameter[k - 1])));
}

std::vector<double> draw_radii(std::int64_t count, const Grading& grading, Rng& rng) {
  // Segment k holds mass dF_k spread evenly over ln d; its number weight is the integral of
  // (dF_k / dl_k) e^(-3 l) over it (a grain's mass goes as d^3).
  const std::size_t segments = grading.diameter.size() - 1;
  std::vector<double> cumulative(segments), low(segments), high(segments);
  double total = 0.0;
  for (std::size_t k = 0; k < segments; ++k) {
    low[k] = std::pow(grading.diameter[k], -3.0);
    high[k] = std::pow(grading.diameter[k + 1], -3.0);
    const double density = (grading.passing[k + 1] - grading.passing[k]) /
                           std::log(grading.diameter[k + 1] / grading.diameter[k]);
    total += density * (low[k] - high[k]) / 3.0;
    cumulative[k] = total;
  }
  std::vector<double> r(static_cast<std::size_t>(count));
  for (double& x : r) {
    const double pick = rng.uniform() * total;
    const std::size_t k = std::min<std::size_t>(
        static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin()),
        segments - 1);
    const double inverse_cube = low[k] - rng.uniform() * (low[k] - high[k]);  // d^-3, uniform
    x = 0.5 * std::cbrt(1.0 / inverse_cube);
  }
  return r;
}

double mass_passing(const std::vector<double>& radii, double diameter) {
  double below = 0.0, all = 0.0;
  for (double r : radii) {
    all += r * r * r;
    if (2.0 * r <= diameter) below += r * r * r;
  }
  return all > 0.0 ? below / all : 0.0;
}

double diameter_passing(const std::vector<double>& radii, double fraction) {
  std::vector<double> sorted = radii;
  std::sort(sorted.begin(), sorted.end());
  double all = 0.0;
  for (double r : sorted) all += r * r * r;
  double below = 0.0;
  for (double r : sorted) {
    below += r * r * r;
    if (below >= fraction * all) return 2.0 * r;
  }
  return sorted.empty() ? 0.0 : 2.0 * sorted.back();
}

std::vector<PackedGrain> place_at_random(const std::vector<double>& radii, Vec3 lo, Vec3 hi,
                                         Rng& rng) {
  const double r_max = radii.empty() ? 0.0 : *std::max_element(radii.begin(), radii.end());
  const double cell = 2.0 * r_max;
  int count[3];
  for (int a = 0; a < 3; ++a) count[a] = std::max(1, static_cast<int>((hi[a] - lo[a]) / cell));
  std::vector<std::vector<std::int32_t>> cells(static_cast<std::size_t>(count[0]) * count[1] * count[2]);
  auto coord = [&](const Vec3& x, int a) {
    return std::clamp(static_cast<int>((x[a] - lo[a]) / (hi[a] - lo[a]) * count[a]), 0, count[a] - 1);
  };

  std::vector<std::size_t> order(radii.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return radii[a] > radii[b]; });
  std::vector<PackedGrain> placed(radii.size());
  constexpr int kAttempts = 20000;
  for (std::size_t k : order) {
    const double r = radii[k];
    bool done = false;
    for (int attempt = 0; attempt < kAttempts && !done; ++attempt) {
      Vec3 x;
      for (int a = 0; a < 3; ++a) {
        if (hi[a] - lo[a] < 2 * r)
          throw std::runtime_error("a grain of radius " + std::to_string(r) +
                                   " m does not fit in the box");
        x[a] = rng.uniform(lo[a] + r, hi[a] - r);
      }
      const int c[3] = {coord(x, 0), coord(x, 1), coord(x, 2)};
      bool free = true;
      for (int dz = -1; dz <= 1 && free; ++dz)
        for (int dy = -1; dy <= 1 && free; ++dy)
          for (int dx = -1; dx <= 1 && free; ++dx) {
            const int o[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
            if (o[0] < 0 || o[1] < 0 || o[2] < 0 || o[0] >= count[0] || o[1] >= count[1] || o[2] >= count[2])
              continue;
            for (std::int32_t j : cells[(o[2] * count[1] + o[1]) * count[0] + o[0]]) {
              const double reach = r + placed[j].radius;
              if (norm2(placed[j].position - x) < reach * reach) {
                free = false;
                break;
              }
            }
          }
      if (!free) continue;
      placed[k] = {x, r};
      cells[(c[2] * count[1] + c[1]) * count[0] + c[0]].push_back(static_cast<std::int32_t>(k));
      done = true;
    }
    if (!done)
      throw std::runtime_error("could not place grain " + std::to_string(k) + " of " +
                               std::to_string(radii.size()) + " after " +
                               std::to_string(kAttempts) + " random tries: the cloud is too dense");
  }
  return placed;
}

}  // namespace quicksand
