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
