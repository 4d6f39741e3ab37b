#include "engine/pore/partition.hpp"

#include <metis.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "engine/pore/cell_graph.hpp"

namespace quicksand::pore {
namespace {

static_assert(std::is_same_v<idx_t, std::int32_t>, "Debian's METIS 5.1 has 32-bit idx_t");

// Recursive bisection, not k-way with METIS_OPTION_CONTIG: about 5 times faster with a smaller edge
// cut, and move_fragments() below reconnects its few disconnected parts (docs/physics.md section 3
// item 2 has the measurements).
std::vector<std::int32_t> metis_recursive(std::span<const Cell> neighbours, std::int32_t n_parts,
                                          int seed) {
  const std::size_t n = neighbours.size();
  std::vector<idx_t> xadj(n + 1, 0), adjncy;
  adjncy.reserve(4 * n);
  for (std::size_t c = 0; c < n; ++c) {
    for (const std::int32_t d : neighbours[c]) {
      if (d != kHull) adjncy.push_back(d);
    }
    xadj[c + 1] = static_cast<idx_t>(adjncy.size());
  }
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_NUMBERING] = 0;
  options[METIS_OPTION_SEED] = seed;
  idx_t n_vertices = static_cast<idx_t>(n), n_constraints = 1, parts = n_parts, edge_cut = 0;
  std::vector<idx_t> part(n, 0);
  const int status = METIS_PartGraphRecursive(&n_vertices, &n_constraints, xadj.data(),
                                              adjncy.data(), nullptr, nullptr, nullptr, &parts,
                                              nullptr, nullptr, options, &edge_cut, part.data());
  if (status != METIS_OK) {
    throw std::runtime_error("pore mesh: METIS_PartGraphRecursive failed (status " +
                             std::to_string(status) + ") partitioning " + std::to_string(n) +
                             " cells into " + std::to_string(n_parts) + " parts");
  }
  return part;
}

// Cells grouped by a label in [0, n_labels): CSR offsets and cell lists in ascending cell order.
struct Groups {
  std::vector<std::int32_t> begin, cells;
};
Groups group_by(std::span<const std::int32_t> label, std::int32_t n_labels) {
  Groups g{std::vector<std::int32_t>(static_cast<std::size_t>(n_labels) + 1, 0),
           std::vector<std::int32_t>(label.size())};
  for (const std::int32_t l : label) ++g.begin[l + 1];
  std::partial_sum(g.begin.begin(), g.begin.end(), g.begin.begin());
  std::vector<std::int32_t> fill(g.begin.begin(), g.begin.end() - 1);
  for (std::size_t c = 0; c < label.size(); ++c)
    g.cells[fill[label[c]]++] = static_cast<std::int32_t>(c);
  return g;
}

// Face-connected components of each part; component ids in order of their smallest cell.
std::int32_t part_components(std::span<const Cell> neighbours, std::span<const std::int32_t> part,
                             std::vector<std::int32_t>& component) {
  component.assign(part.size(), -1);
  std::vector<std::int32_t> stack;
  std::int32_t n_components = 0;
  for (std::size_t seed_cell = 0; seed_cell < part.size(); ++seed_cell) {
    if (component[seed_cell] >= 0) continue;
    component[seed_cell] = n_components;
    stack.assign(1, static_cast<std::int32_t>(seed_cell));
    while (!stack.empty()) {
      const std::int32_t c = stack.back();
      stack.pop_back();
      for (const std::int32_t d : neighbours[c]) {
        if (d != kHull && component[d] < 0 && part[d] == part[c]) {
          component[d] = n_components;
          stack.push_back(d);
        }
      }
    }
    ++n_components;
  }
  return n_components;
}

// The parts other than `own` across the faces of `cells`, with the number of faces shared.
std::vector<std::pair<std::int32_t, int>> neighbour_parts(std::span<const Cell> neighbours,
                                                          std::span<const std::int32_t> part,
                                                          std::span<const std::int32_t> cells,
                                                          std::int32_t own) {
  std::vector<std::pair<std::int32_t, int>> seen;  // a handful of entries: a linear search
  for (const std::int32_t c : cells) {
    for (const std::int32_t d : neighbours[c]) {
      if (d == kHull || part[d] == own) continue;
      auto it =
          std::find_if(seen.begin(), seen.end(), [&](const auto& s) { return s.first == part[d]; });
      if (it == seen.end()) {
        seen.emplace_back(part[d], 1);
      } else {
        ++it->second;
      }
    }
  }
  return seen;
}

// A part that METIS left in pieces keeps its largest piece; each other piece joins the part it
// shares most faces with. Every move merges two components, so this ends.
std::size_t move_fragments(std::span<const Cell> neighbours, std::vector<std::int32_t>& part,
                           std::int32_t n_parts) {
  std::size_t moved = 0;
  std::vector<std::int32_t> component;
  for (;;) {
    const std::int32_t n_components = part_components(neighbours, part, component);
    if (n_components == n_parts) return moved;  // no part is empty here
    const Groups pieces = group_by(component, n_components);
    auto piece = [&](std::int32_t i) {
      return std::span<const std::int32_t>(
          pieces.cells.data() + pieces.begin[i],
          static_cast<std::size_t>(pieces.begin[i + 1] - pieces.begin[i]));
    };
    std::vector<std::int32_t> main_piece(static_cast<std::size_t>(n_parts), -1);
    for (std::int32_t i = 0; i < n_components; ++i) {
      std::int32_t& m = main_piece[part[piece(i)[0]]];
      if (m < 0 || piece(i).size() > piece(m).size()) m = i;
    }
    for (std::int32_t i = 0; i < n_components; ++i) {
      const auto cells = piece(i);
      const std::int32_t own = part[cells[0]];
      if (main_piece[own] == i) continue;
      std::pair<std::int32_t, int> best{-1, 0};
      for (const auto& [p, faces] : neighbour_parts(neighbours, part, cells, own)) {
        if (faces > best.second || (faces == best.second && p < best.first)) best = {p, faces};
      }
      for (const std::int32_t c : cells) part[c] = best.first;
      ++moved;
    }
  }
}

// Parts with V0_P below kSliverFraction of the mean cell volume (with Nc = 1: the slivers) join
// the neighbouring non-tiny part of largest V0_P, so no pressure divides by a vanishing volume. A
// tiny part whose neighbours are all tiny waits for a later sweep; some tiny part always borders a
// non-tiny one (the graph is connected, and the largest part is not tiny), so this ends.
std::size_t merge_tiny_parts(std::span<const Cell> neighbours, std::span<const double> volume,
                             std::vector<std::int32_t>& part, std::int32_t n_parts) {
  std::vector<double> part_volume(static_cast<std::size_t>(n_parts), 0.0);
  double total = 0.0;
  for (std::size_t c = 0; c < part.size(); ++c) {
    part_volume[part[c]] += volume[c];
    total += volume[c];
  }
  const double threshold = kSliverFraction * total / static_cast<double>(part.size());
  std::vector<char> tiny(static_cast<std::size_t>(n_parts), 0);
  for (std::int32_t p = 0; p < n_parts; ++p) tiny[p] = part_volume[p] < threshold;
  // Cells of tiny parts only: a tiny part only ever absorbs into a non-tiny one, whose cell list
  // is never needed.
  const Groups members = group_by(part, n_parts);
  std::size_t merged = 0;
  for (bool progress = true; progress;) {
    progress = false;
    for (std::int32_t p = 0; p < n_parts; ++p) {
      if (!tiny[p]) continue;
      const std::span<const std::int32_t> cells(
          members.cells.data() + members.begin[p],
          static_cast<std::size_t>(members.begin[p + 1] - members.begin[p]));
      std::int32_t target = -1;
      for (const auto& entry : neighbour_parts(neighbours, part, cells, p)) {
        const std::int32_t q = entry.first;
        if (tiny[q]) continue;
        if (target < 0 || part_volume[q] > part_volume[target] ||
            (part_volume[q] == part_volume[target] && q < target)) {
          target = q;
        }
      }
      if (target < 0) continue;
      for (const std::int32_t c : cells) part[c] = target;
      part_volume[target] += part_volume[p];
      tiny[p] = 0;
      ++merged;
      progress = true;
    }
  }
  return merged;
}

// Renumbers the parts in order of their first cell, dropping empty ones; returns their number.
std::int32_t renumber_parts(std::vector<std::int32_t>& part, std::int32_t n_parts) {
  std::vector<std::int32_t> new_id(static_cast<std::size_t>(n_parts), -1);
  std::int32_t next = 0;
  for (std::int32_t& p : part) {
    if (new_id[p] < 0) new_id[p] = next++;
    p = new_id[p];
  }
  return next;
}

}  // namespace

Partition partition_cells(std::span<const Cell> neighbours,
                          std::span<const double> reference_volume, double cells_per_part,
                          int seed) {
  const std::size_t n = neighbours.size();
  if (n == 0 || reference_volume.size() != n) {
    throw std::invalid_argument("pore mesh: partition needs one reference volume per cell");
  }
  if (!(cells_per_part >= 1.0)) {
    throw std::invalid_argument("pore mesh: cells per part must be >= 1, got " +
                                std::to_string(cells_per_part));
  }
  const auto target =
      static_cast<std::int32_t>(std::max(1.0, std::round(static_cast<double>(n) / cells_per_part)));
  Partition out;
  std::int32_t n_parts = target;
  if (static_cast<std::size_t>(target) == n) {
    out.part.resize(n);
    std::iota(out.part.begin(), out.part.end(), 0);
  } else if (target == 1) {
    out.part.assign(n, 0);
  } else {
    out.part = metis_recursive(neighbours, target, seed);
    n_parts = renumber_parts(out.part, target);  // METIS may leave a part empty (large Nc/n)
    out.fragments_moved = move_fragments(neighbours, out.part, n_parts);
  }
  out.tiny_parts_merged = merge_tiny_parts(neighbours, reference_volume, out.part, n_parts);
  out.n_parts = renumber_parts(out.part, n_parts);
  return out;
}

Partition inherit_partition(std::span<const Cell> neighbours, std::span<const double> reference_volume,
                            std::vector<std::int32_t> part, std::int32_t n_parts) {
  const std::size_t n = neighbours.size();
  if (n == 0 || reference_volume.size() != n || part.size() != n || n_parts < 1)
    throw std::invalid_argument("pore mesh: inheriting parts needs one part and reference volume per cell");
  // Sweeps over the unassigned cells, each taking the part it shares most faces with among its
  // assigned neighbours; the cell graph is connected, so every sweep assigns some while any are left.
  if (std::none_of(part.begin(), part.end(), [](std::int32_t p) { return p >= 0; })) part.assign(n, 0);
  for (bool left = true; left;) {
    left = false;
    const std::vector<std::int32_t> before = part;
    for (std::size_t c = 0; c < n; ++c) {
      if (before[c] >= 0) continue;
      std::pair<std::int32_t, int> best{-1, 0};
      for (const std::int32_t d : neighbours[c]) {
        if (d == kHull || before[static_cast<std::size_t>(d)] < 0) continue;
        const std::int32_t q = before[static_cast<std::size_t>(d)];
        int faces = 0;
        for (const std::int32_t e : neighbours[c]) faces += e != kHull && before[static_cast<std::size_t>(e)] == q;
        if (faces > best.second || (faces == best.second && q < best.first)) best = {q, faces};
      }
      part[c] = best.first;
      left = left || best.first < 0;
    }
    if (left && part == before) throw std::invalid_argument("pore mesh: cells no part can reach");
  }
  Partition out;
  out.part = std::move(part);
  std::int32_t kept = renumber_parts(out.part, n_parts);
  out.fragments_moved = move_fragments(neighbours, out.part, kept);
  out.tiny_parts_merged = merge_tiny_parts(neighbours, reference_volume, out.part, kept);
  out.n_parts = renumber_parts(out.part, kept);
  return out;
}

}  // namespace quicksand::pore
