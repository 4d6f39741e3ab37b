#include "engine/pore/pore_mesh.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "engine/pore/cell_graph.hpp"
#include "engine/pore/partition.hpp"
#include "engine/pore/tet_geometry.hpp"
#include "engine/pore/triangulation.hpp"

namespace quicksand::pore {
namespace {

std::atomic<std::size_t> meshes_built{0};

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("pore mesh: " + what);
}

std::string describe(const Vec3& x) {
  std::ostringstream s;
  s.precision(17);
  s << '(' << x.x << ", " << x.y << ", " << x.z << ')';
  return s.str();
}

// Ascending vertices; an odd sorting permutation would flip the orientation, so the last two are
// swapped back. Even permutations keep the signed volume exactly.
Cell canonical(Cell c) {
  bool odd = false;
  for (int i = 1; i < 4; ++i) {
    for (int j = i; j > 0 && c[j - 1] > c[j]; --j) {
      std::swap(c[j - 1], c[j]);
      odd = !odd;
    }
  }
  if (odd) std::swap(c[2], c[3]);
  return c;
}

void check_centres(std::span<const Vec3> centres) {
  if (centres.size() < 4) {
    fail("needs at least 4 grain centres for a cell, got " + std::to_string(centres.size()));
  }
  if (centres.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    fail("more grains than 32-bit cell indices can address");
  }
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Vec3& x = centres[i];
    if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z)) {
      fail("grain " + std::to_string(i) + " has a non-finite centre " + describe(x));
    }
  }
  // CGAL would silently merge coincident points and drop a grain from the mesh.
  std::vector<std::int32_t> order(centres.size());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](std::int32_t i) { return std::array{centres[i].x, centres[i].y, centres[i].z}; };
  std::sort(order.begin(), order.end(),
            [&](std::int32_t a, std::int32_t b) { return key(a) < key(b); });
  for (std::size_t i = 1; i < order.size(); ++i) {
    if (key(order[i - 1]) == key(order[i])) {
      fail("grains " + std::to_string(order[i - 1]) + " and " + std::to_string(order[i]) +
           " share the centre " + describe(centres[order[i]]));
    }
  }
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Whether three or more of the cell's corners are grains of the same wall.
bool is_wall_cell(const Cell& c, std::span<const std::uint8_t> wall_grains) {
  for (int w = 0; w < kWallBits; ++w) {
    int corners = 0;
    for (const std::int32_t g : c) corners += (wall_grains[static_cast<std::size_t>(g)] >> w) & 1;
    if (corners >= 3) return true;
  }
  return false;
}

// wall_grains is empty or one per centre.
void check_wall_grains(std::span<const std::uint8_t> wall_grains, std::size_t n_centres) {
  if (!wall_grains.empty() && wall_grains.size() != n_centres)
    fail("wall_grains holds " + std::to_string(wall_grains.size()) + " grains, the centres " +
         std::to_string(n_centres));
}

}  // namespace

std::vector<char> kept_cells(std::span<const Cell> cells, std::span<const std::uint8_t> wall_grains) {
  std::vector<char> kept(cells.size(), 1);
  if (wall_grains.empty()) return kept;
  for (std::size_t c = 0; c < cells.size(); ++c) kept[c] = !is_wall_cell(cells[c], wall_grains);
  // Of the rest, the largest face-connected piece (the first in cell order among equals): leaving
  // the wall cells out may cut a corner off, and a piece with no neighbour could join no part.
  const std::vector<Cell> neighbours = face_neighbours(cells);
  std::vector<std::int32_t> piece(cells.size(), -1), sizes;
  for (std::size_t start = 0; start < cells.size(); ++start) {
    if (!kept[start] || piece[start] >= 0) continue;
    const auto id = static_cast<std::int32_t>(sizes.size());
    std::vector<std::int32_t> stack{static_cast<std::int32_t>(start)};
    piece[start] = id;
    std::int32_t size = 0;
    while (!stack.empty()) {
      const std::int32_t c = stack.back();
      stack.pop_back();
      ++size;
      for (const std::int32_t d : neighbours[static_cast<std::size_t>(c)])
        if (d != kHull && kept[static_cast<std::size_t>(d)] && piece[static_cast<std::size_t>(d)] < 0) {
          piece[static_cast<std::size_t>(d)] = id;
          stack.push_back(d);
        }
    }
    sizes.push_back(size);
  }
  if (sizes.empty()) fail("every cell has three corners on one wall's grains: no cell is left");
  const auto largest = static_cast<std::int32_t>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  for (std::size_t c = 0; c < cells.size(); ++c) kept[c] = piece[c] == largest;
  return kept;
}

void validate(const PoreMesh& mesh, std::size_t n_grains) {
  const std::size_t n = mesh.cells.size();
  if (n == 0) fail("no cells");
  if (mesh.part.size() != n) {
    fail(std::to_string(n) + " cells but " + std::to_string(mesh.part.size()) + " part ids");
  }
  if (mesh.reference_volume.size() != n) {
    fail(std::to_string(n) + " cells but " + std::to_string(mesh.reference_volume.size()) +
         " reference volumes");
  }
  if (mesh.n_parts < 1 || static_cast<std::size_t>(mesh.n_parts) > n) {
    fail(std::to_string(mesh.n_parts) + " parts for " + std::to_string(n) + " cells");
  }
  std::vector<double> part_volume(static_cast<std::size_t>(mesh.n_parts), 0.0);
  std::vector<std::size_t> part_cells(static_cast<std::size_t>(mesh.n_parts), 0);
  for (std::size_t c = 0; c < n; ++c) {
    const Cell& v = mesh.cells[c];
    for (int k = 0; k < 4; ++k) {
      if (v[k] < 0 || static_cast<std::size_t>(v[k]) >= n_grains) {
        fail("cell " + std::to_string(c) + " has grain index " + std::to_string(v[k]) +
             " outside [0, " + std::to_string(n_grains) + ")");
      }
      for (int j = 0; j < k; ++j) {
        if (v[j] == v[k])
          fail("cell " + std::to_string(c) + " repeats grain " + std::to_string(v[k]));
      }
    }
    const std::int32_t p = mesh.part[c];
    if (p < 0 || p >= mesh.n_parts) {
      fail("cell " + std::to_string(c) + " is in part " + std::to_string(p) + " outside [0, " +
           std::to_string(mesh.n_parts) + ")");
    }
    if (!std::isfinite(mesh.reference_volume[c])) {
      fail("cell " + std::to_string(c) + " has a non-finite reference volume");
    }
    part_volume[p] += mesh.reference_volume[c];
    ++part_cells[p];
  }
  for (std::int32_t p = 0; p < mesh.n_parts; ++p) {
    if (part_cells[p] == 0) fail("part " + std::to_string(p) + " has no cells");
    if (!(part_volume[p] > 0.0)) {
      fail("part " + std::to_string(p) + " has reference volume " + std::to_string(part_volume[p]) +
           " <= 0");
    }
  }
}

PoreMesh make_pore_mesh(std::vector<Cell> cells, std::vector<std::int32_t> part,
                        std::vector<double> reference_volume, std::int32_t n_parts,
                        std::size_t n_grains) {
  PoreMesh mesh{std::move(cells), std::move(part), std::move(reference_volume), n_parts};
  validate(mesh, n_grains);
  return mesh;
}

TriangulatedCells triangulate_cells(std::span<const Vec3> centres, std::span<const std::uint8_t> wall_grains) {
  check_centres(centres);
  const auto t0 = std::chrono::steady_clock::now();
  TriangulatedCells out;
  meshes_built.fetch_add(1, std::memory_order_relaxed);
  check_wall_grains(wall_grains, centres.size());
  out.cells = delaunay_cells(centres);
  for (Cell& c : out.cells) c = canonical(c);
  // Cell order independent of CGAL's internal storage; METIS sees the cells in this order.
  auto sorted_key = [](const Cell& c) {
    return std::array{c[0], c[1], std::min(c[2], c[3]), std::max(c[2], c[3])};
  };
  std::sort(out.cells.begin(), out.cells.end(),
            [&](const Cell& a, const Cell& b) { return sorted_key(a) < sorted_key(b); });
  if (!wall_grains.empty()) {
    const std::vector<char> kept = kept_cells(out.cells, wall_grains);
    std::vector<Cell> cells;
    for (std::size_t c = 0; c < out.cells.size(); ++c) {
      if (kept[c]) cells.push_back(out.cells[c]);
      else if (is_wall_cell(out.cells[c], wall_grains)) ++out.wall_cells_left_out;
      else ++out.cut_off_cells_left_out;
    }
    out.cells = std::move(cells);
  }
  out.volume.resize(out.cells.size());
  for (std::size_t c = 0; c < out.cells.size(); ++c) {
    const Cell& v = out.cells[c];
    out.volume[c] = tet_volume(centres[v[0]], centres[v[1]], centres[v[2]], centres[v[3]]);
  }
  out.seconds = seconds_since(t0);
  return out;
}

MeshReport describe_mesh(const PoreMesh& mesh, const TriangulatedCells& cells, const Partition& partition,
                         double partition_seconds) {
  const std::size_t n = mesh.cells.size();
  const double mean_volume = std::accumulate(cells.volume.begin(), cells.volume.end(), 0.0) / static_cast<double>(n);
  MeshReport r;
  r.n_cells = n;
  r.min_relative_volume = std::numeric_limits<double>::infinity();
  for (const double v : cells.volume) {
    if (v < kSliverFraction * mean_volume) ++r.n_slivers;
    r.min_relative_volume = std::min(r.min_relative_volume, std::abs(v) / mean_volume);
  }
  r.n_parts = mesh.n_parts;
  std::vector<double> count(static_cast<std::size_t>(mesh.n_parts), 0.0);
  for (const std::int32_t p : mesh.part) count[p] += 1.0;
  r.cells_per_part_mean = static_cast<double>(n) / mesh.n_parts;
  double square_sum = 0.0;
  for (const double k : count) square_sum += (k - r.cells_per_part_mean) * (k - r.cells_per_part_mean);
  r.cells_per_part_std = std::sqrt(square_sum / mesh.n_parts);
  r.fragments_moved = partition.fragments_moved;
  r.tiny_parts_merged = partition.tiny_parts_merged;
  r.wall_cells_left_out = cells.wall_cells_left_out;
  r.cut_off_cells_left_out = cells.cut_off_cells_left_out;
  r.triangulation_seconds = cells.seconds;
  r.partition_seconds = partition_seconds;
  return r;
}

namespace {

// Every cell, the wall cells partitioned apart: the kept cells by METIS, then each wall cell (and
// each cell they cut off) in the part of the neighbour it shares most faces with.
PoreMesh join_wall_cells(std::span<const Vec3> centres, double cells_per_part, int seed, MeshReport* report,
                         std::span<const std::uint8_t> wall_grains) {
  check_wall_grains(wall_grains, centres.size());
  TriangulatedCells all = triangulate_cells(centres);
  const auto t1 = std::chrono::steady_clock::now();
  const std::vector<char> kept = kept_cells(all.cells, wall_grains);
  std::vector<Cell> inner;
  std::vector<double> inner_volume;
  for (std::size_t c = 0; c < all.cells.size(); ++c)
    if (kept[c]) {
      inner.push_back(all.cells[c]);
      inner_volume.push_back(all.volume[c]);
    }
  const Partition inner_parts = partition_cells(face_neighbours(inner), inner_volume, cells_per_part, seed);
  std::vector<std::int32_t> part(all.cells.size(), -1);
  for (std::size_t c = 0, k = 0; c < all.cells.size(); ++c)
    if (kept[c]) part[c] = inner_parts.part[k++];
  Partition partition = inherit_partition(face_neighbours(all.cells), all.volume, std::move(part), inner_parts.n_parts);
  partition.fragments_moved += inner_parts.fragments_moved;
  partition.tiny_parts_merged += inner_parts.tiny_parts_merged;
  const double partition_seconds = seconds_since(t1);
  PoreMesh mesh{all.cells, partition.part, all.volume, partition.n_parts};
  if (report != nullptr) {
    *report = describe_mesh(mesh, all, partition, partition_seconds);
    report->wall_cells_joined = all.cells.size() - inner.size();
  }
  return mesh;
}

}  // namespace

PoreMesh build_pore_mesh(std::span<const Vec3> centres, double cells_per_part, int seed, MeshReport* report,
                         std::span<const std::uint8_t> wall_grains, WallCells rule) {
  if (!(cells_per_part >= 1.0) || !std::isfinite(cells_per_part)) {
    fail("cells per part (Nc) must be a finite number >= 1, got " + std::to_string(cells_per_part));
  }
  if (rule == WallCells::joined && !wall_grains.empty())
    return join_wall_cells(centres, cells_per_part, seed, report, wall_grains);
  TriangulatedCells cells = triangulate_cells(centres, wall_grains);
  const auto t1 = std::chrono::steady_clock::now();
  Partition partition = partition_cells(face_neighbours(cells.cells), cells.volume, cells_per_part, seed);
  const double partition_seconds = seconds_since(t1);
  PoreMesh mesh{cells.cells, partition.part, cells.volume, partition.n_parts};
  if (report != nullptr) *report = describe_mesh(mesh, cells, partition, partition_seconds);
  return mesh;
}

std::size_t pore_meshes_built() { return meshes_built.load(std::memory_order_relaxed); }

}  // namespace quicksand::pore
