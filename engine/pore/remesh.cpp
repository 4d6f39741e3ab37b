#include "engine/pore/remesh.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>

#include "engine/pore/cell_graph.hpp"
#include "engine/pore/tet_geometry.hpp"
#include "engine/pore/tet_overlap.hpp"

namespace quicksand::pore {
namespace {

Tet corners(const Cell& c, std::span<const Vec3> x) { return {x[c[0]], x[c[1]], x[c[2]], x[c[3]]}; }

struct Bounds {
  Vec3 lo, hi;
};

Bounds bounds(std::span<const Vec3> points) {
  Bounds b{points[0], points[0]};
  for (const Vec3& p : points)
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = std::min(b.lo[a], p[a]);
      b.hi[a] = std::max(b.hi[a], p[a]);
    }
  return b;
}

// The old cells binned by their bounding boxes on a uniform grid of about eight cells a bin: the
// candidates a new cell can overlap are the old cells in the bins its own box touches.
class CellGrid {
 public:
  CellGrid(const PoreMesh& mesh, std::span<const Vec3> x) {
    const Bounds all = bounds(x);
    lo_ = all.lo;
    const Vec3 span = all.hi - all.lo;
    const double volume = std::max(span.x * span.y * span.z, 1e-300);
    bin_ =
        std::cbrt(8.0 * volume / static_cast<double>(std::max<std::size_t>(mesh.cells.size(), 1)));
    for (int a = 0; a < 3; ++a) n_[a] = std::max(1, static_cast<int>(std::ceil(span[a] / bin_)));
    std::vector<std::int32_t> count(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2] + 1, 0);
    for_each_bin(mesh, x, [&](std::size_t bin, std::int32_t) { ++count[bin + 1]; });
    std::partial_sum(count.begin(), count.end(), count.begin());
    begin_ = count;
    cells_.resize(static_cast<std::size_t>(begin_.back()));
    for_each_bin(mesh, x, [&](std::size_t bin, std::int32_t c) { cells_[count[bin]++] = c; });
  }

  // The old cells whose boxes share a bin with `b`, ascending, each once.
  void candidates(const Bounds& b, std::vector<std::int32_t>& out) const {
    out.clear();
    const auto [i0, i1] = range(b);
    for (int i = i0[0]; i <= i1[0]; ++i)
      for (int j = i0[1]; j <= i1[1]; ++j)
        for (int k = i0[2]; k <= i1[2]; ++k) {
          const std::size_t bin = index(i, j, k);
          out.insert(out.end(), cells_.begin() + begin_[bin], cells_.begin() + begin_[bin + 1]);
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

 private:
  using Index = std::array<int, 3>;
  std::pair<Index, Index> range(const Bounds& b) const {
    Index i0, i1;
    for (int a = 0; a < 3; ++a) {
      i0[a] = std::clamp(static_cast<int>(std::floor((b.lo[a] - lo_[a]) / bin_)), 0, n_[a] - 1);
      i1[a] = std::clamp(static_cast<int>(std::floor((b.hi[a] - lo_[a]) / bin_)), 0, n_[a] - 1);
    }
    return {i0, i1};
  }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(i) * n_[1] + j) * n_[2] + k;
  }
  template <class F>
  void for_each_bin(const PoreMesh& mesh, std::span<const Vec3> x, F f) const {
    for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
      const auto [i0, i1] = range(bounds(corners(mesh.cells[c], x)));
      for (int i = i0[0]; i <= i1[0]; ++i)
        for (int j = i0[1]; j <= i1[1]; ++j)
          for (int k = i0[2]; k <= i1[2]; ++k) f(index(i, j, k), static_cast<std::int32_t>(c));
    }
  }

  Vec3 lo_;
  double bin_ = 1.0;
  Index n_{1, 1, 1};
  std::vector<std::int32_t> begin_, cells_;
};

bool overlapping(const Bounds& a, const Bounds& b) {
  for (int i = 0; i < 3; ++i)
    if (a.hi[i] < b.lo[i] || b.hi[i] < a.lo[i]) return false;
  return true;
}

// W and V0 per unit of volume in each old cell (its part's, with the sign of the cell's volume), and
// in space no old cell covers.
struct Densities {
  std::vector<double> water, reference;  // per old cell
  double free_water = 1.0, free_reference = 1.0;
};

// An inverted cell (V < 0) takes its share with the sign of its volume: the part's volume, and so
// its pressure, counts it so, and a mesh folded over covers the space it folds with a net once.
Densities densities(const WaterState& old, std::span<const Vec3> x) {
  const PoreMesh& mesh = old.mesh;
  std::vector<double> volume(static_cast<std::size_t>(mesh.n_parts), 0.0);  // V_P = sum V_c
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const Cell& v = mesh.cells[c];
    volume[mesh.part[c]] += tet_volume(x[v[0]], x[v[1]], x[v[2]], x[v[3]]);
  }
  Densities d;
  d.water.resize(mesh.cells.size());
  d.reference.resize(mesh.cells.size());
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const std::int32_t p = mesh.part[c];
    const Cell& v = mesh.cells[c];
    const double sign = tet_volume(x[v[0]], x[v[1]], x[v[2]], x[v[3]]) < 0.0 ? -1.0 : 1.0;
    // A part of no volume holds no space: its water is left to the layer.
    d.water[c] = volume[p] != 0.0 ? sign * old.water[p] / volume[p] : 0.0;
    d.reference[c] = volume[p] != 0.0 ? sign * old.reference[p] / volume[p] : 0.0;
  }
  if (old.layer && old.layer->volume > 0.0) {
    d.free_water = old.layer->water / old.layer->volume;
    d.free_reference = old.layer->reference / old.layer->volume;
  }
  return d;
}

void check_sizes(const WaterState& old, std::span<const Cell> cells, std::span<const Vec3> x) {
  const auto parts = static_cast<std::size_t>(old.mesh.n_parts);
  if (old.water.size() != parts || old.reference.size() != parts)
    throw std::invalid_argument("remesh: the old water has " + std::to_string(old.water.size()) +
                                " and " + std::to_string(old.reference.size()) + " entries for " +
                                std::to_string(parts) + " parts");
  for (const std::span<const Cell> m : {std::span<const Cell>(old.mesh.cells), cells})
    for (const Cell& c : m)
      for (const std::int32_t v : c)
        if (v < 0 || static_cast<std::size_t>(v) >= x.size())
          throw std::invalid_argument("remesh: a cell's corner " + std::to_string(v) +
                                      " is not one of the " + std::to_string(x.size()) + " grains");
}

// The old part holding most of a new cell: (part, net volume) pairs, the largest, the lowest part
// among equals.
struct Shares {
  std::vector<std::pair<std::int32_t, double>> part;
  void add(std::int32_t p, double v) {
    for (auto& [q, sum] : part)
      if (q == p) {
        sum += v;
        return;
      }
    part.emplace_back(p, v);
  }
  std::int32_t largest() const {
    std::pair<std::int32_t, double> best{-1, 0.0};
    for (const auto& [q, v] : part)
      if (v > best.second || (v == best.second && best.first >= 0 && q < best.first)) best = {q, v};
    return best.first;
  }
};

}  // namespace

CellWater carry_to_cells(const WaterState& old, std::span<const Cell> cells,
                         std::span<const Vec3> x) {
  check_sizes(old, cells, x);
  const Densities rho = densities(old, x);
  const CellGrid grid(old.mesh, x);
  const auto n_new = static_cast<std::ptrdiff_t>(cells.size());
  CellWater out;
  out.water.resize(cells.size());
  out.reference.resize(cells.size());
  out.old_part.resize(cells.size());
#pragma omp parallel
  {
    std::vector<std::int32_t> candidates;
    Shares shares;
#pragma omp for schedule(dynamic, 64)
    for (std::ptrdiff_t d = 0; d < n_new; ++d) {
      const Tet t = corners(cells[d], x);
      const Bounds b = bounds(t);
      grid.candidates(b, candidates);
      shares.part.clear();
      double covered = 0.0, w = 0.0, v0 = 0.0;
      for (const std::int32_t c : candidates) {
        const Tet s = corners(old.mesh.cells[c], x);
        if (!overlapping(b, bounds(s))) continue;
        const double o = overlap_volume(s, t);
        if (o == 0.0) continue;
        const double net = tet_volume(s[0], s[1], s[2], s[3]) < 0.0 ? -o : o;
        covered += net;
        w += rho.water[c] * o;
        v0 += rho.reference[c] * o;
        shares.add(old.mesh.part[c], net);
      }
      // The mean density of what covers the cell, times its volume: the net cover of a mesh that
      // folded over is not always exactly once.
      const double size = std::abs(tet_volume(t[0], t[1], t[2], t[3]));
      const double rest = std::max(0.0, size - covered);
      const double scale = covered + rest > 0.0 ? size / (covered + rest) : 0.0;
      out.water[d] = (w + rho.free_water * rest) * scale;
      out.reference[d] = (v0 + rho.free_reference * rest) * scale;
      out.old_part[d] = shares.largest();
    }
  }
  return out;
}

CarriedWater collect_water(const WaterState& old, CellWater cells,
                           std::span<const std::int32_t> part, std::int32_t n_parts) {
  CarriedWater out;
  out.part_water.assign(static_cast<std::size_t>(n_parts), 0.0);
  for (std::size_t d = 0; d < part.size(); ++d) out.part_water[part[d]] += cells.water[d];
  out.cell_reference = std::move(cells.reference);
  if (old.layer) {
    // Whatever the new parts did not take stays in the layer: the total is the old one.
    double total_water = old.layer->water, total_reference = old.layer->reference;
    for (std::int32_t p = 0; p < old.mesh.n_parts; ++p) {
      total_water += old.water[p];
      total_reference += old.reference[p];
    }
    LayerWater layer;
    layer.water = total_water - std::accumulate(out.part_water.begin(), out.part_water.end(), 0.0);
    layer.reference = total_reference -
                      std::accumulate(out.cell_reference.begin(), out.cell_reference.end(), 0.0);
    out.layer = layer;
  }
  return out;
}

CarriedWater carry_water(const WaterState& old, const PoreMesh& fresh, std::span<const Vec3> x) {
  return collect_water(old, carry_to_cells(old, fresh.cells, x), fresh.part, fresh.n_parts);
}

Remeshed remesh(const WaterState& old, std::span<const Vec3> x,
                std::span<const std::uint8_t> wall_grains) {
  TriangulatedCells cells = triangulate_cells(x, wall_grains);
  const auto started = std::chrono::steady_clock::now();
  CellWater carried = carry_to_cells(old, cells.cells, x);
  Partition partition = inherit_partition(face_neighbours(cells.cells), cells.volume,
                                          carried.old_part, old.mesh.n_parts);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  Remeshed out;
  out.water = collect_water(old, std::move(carried), partition.part, partition.n_parts);
  out.mesh = {cells.cells, partition.part, out.water.cell_reference, partition.n_parts};
  out.report = describe_mesh(out.mesh, cells, partition, seconds);
  return out;
}

}  // namespace quicksand::pore
