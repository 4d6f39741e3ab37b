#include "engine/pore/pore_constraint.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/pore/cell_graph.hpp"
#include "engine/pore/tet_geometry.hpp"

namespace quicksand::pore {
namespace {

void check_size(const char* what, std::size_t got, std::size_t want) {
  if (got != want) {
    throw std::invalid_argument(std::string("pore constraint: ") + what + " has " +
                                std::to_string(got) + " entries for " + std::to_string(want) +
                                " grains");
  }
}

// V0_P per part, each summed over its cells in mesh order: the order add_forces sums V_P in (its
// cells are sorted stably by part), so V_P == V0_P exactly at the reference positions.
std::vector<double> part_reference_volumes(const PoreMesh& mesh) {
  std::vector<double> v0(static_cast<std::size_t>(mesh.n_parts), 0.0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) v0[mesh.part[c]] += mesh.reference_volume[c];
  return v0;
}

}  // namespace

PoreConstraint::PoreConstraint(PoreMesh mesh, double kw, std::size_t n_grains,
                               std::optional<double> layer_v0)
    : mesh_(std::move(mesh)), kw_(kw), n_grains_(n_grains), layer_v0_(layer_v0) {
  if (!(kw >= 0.0) || !std::isfinite(kw)) {
    throw std::invalid_argument("pore constraint: Kw must be finite and >= 0, got " +
                                std::to_string(kw));
  }
  if (layer_v0_ && !(*layer_v0_ > 0.0 && std::isfinite(*layer_v0_))) {
    throw std::invalid_argument(
        "pore constraint: the boundary layer's reference volume must be finite and > 0, got " +
        std::to_string(*layer_v0_) + " m^3 (is the box around the grain centres?)");
  }
  validate(mesh_, n_grains);
  const std::size_t n_cells = mesh_.cells.size();
  const auto n_parts = static_cast<std::size_t>(mesh_.n_parts);

  std::vector<std::int32_t> order(n_cells);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::int32_t a, std::int32_t b) { return mesh_.part[a] < mesh_.part[b]; });
  cells_.resize(n_cells);
  slot_of_cell_.resize(n_cells);
  cell_volume_.resize(n_cells);
  part_begin_.assign(n_parts + 1, 0);
  for (std::size_t i = 0; i < n_cells; ++i) {
    const std::int32_t c = order[i];
    cells_[i] = mesh_.cells[c];
    slot_of_cell_[c] = static_cast<std::int32_t>(i);
    cell_volume_[i] = mesh_.reference_volume[c];
    ++part_begin_[mesh_.part[c] + 1];
  }
  std::partial_sum(part_begin_.begin(), part_begin_.end(), part_begin_.begin());
  v0_part_ = part_reference_volumes(mesh_);
  v_part_ = v0_part_;
  u_part_.assign(n_parts + 1, 0.0);
  layer_v_ = layer_v0_.value_or(0.0);

  const std::vector<Cell> neighbours = face_neighbours(mesh_.cells);
  for (std::size_t i = 0; i < n_cells; ++i) {
    const std::int32_t c = order[i];
    const std::int32_t p = mesh_.part[c];
    for (int k = 0; k < 4; ++k) {
      const std::int32_t d = neighbours[c][k];
      if (d != kHull && (mesh_.part[d] == p || d < c)) continue;  // no force, or already listed
      const auto& o = kOppositeFace[k];
      const Cell& v = mesh_.cells[c];
      faces_.push_back({v[o[0]], v[o[1]], v[o[2]], p,
                        d == kHull ? static_cast<std::int32_t>(n_parts) : mesh_.part[d]});
    }
  }
  face_force_.assign(faces_.size(), Vec3{});

  grain_begin_.assign(n_grains + 1, 0);
  for (const Face& f : faces_) {
    ++grain_begin_[f.a + 1];
    ++grain_begin_[f.b + 1];
    ++grain_begin_[f.c + 1];
  }
  std::partial_sum(grain_begin_.begin(), grain_begin_.end(), grain_begin_.begin());
  grain_faces_.resize(3 * faces_.size());
  std::vector<std::int32_t> fill(grain_begin_.begin(), grain_begin_.end() - 1);
  for (std::size_t f = 0; f < faces_.size(); ++f) {
    for (const std::int32_t g : {faces_[f].a, faces_[f].b, faces_[f].c}) {
      grain_faces_[fill[g]++] = static_cast<std::int32_t>(f);
    }
  }
}

double PoreConstraint::boundary_layer_volume(const PoreMesh& mesh, double box_volume) {
  const std::vector<double> v0 = part_reference_volumes(mesh);
  return box_volume - std::accumulate(v0.begin(), v0.end(), 0.0);
}

void PoreConstraint::add_forces(std::span<const Vec3> positions, double box_volume,
                                std::span<Vec3> forces, std::size_t threaded_from) {
  check_size("positions", positions.size(), n_grains_);
  check_size("forces", forces.size(), n_grains_);
  const Vec3* x = positions.data();
  const auto n_parts = static_cast<std::ptrdiff_t>(mesh_.n_parts);
  const auto n_faces = static_cast<std::ptrdiff_t>(faces_.size());
  const auto n_grains = static_cast<std::ptrdiff_t>(n_grains_);
  // Each loop writes only its own entries, each sum runs in a fixed order: no atomics and no
  // reduction whose result depends on the number of threads.
#pragma omp parallel if (n_grains > static_cast<std::ptrdiff_t>(threaded_from))
  {
#pragma omp for schedule(static)
    for (std::ptrdiff_t p = 0; p < n_parts; ++p) {
      double volume = 0.0;
      for (std::int32_t i = part_begin_[p]; i < part_begin_[p + 1]; ++i) {
        const Cell& v = cells_[i];
        cell_volume_[i] = tet_volume(x[v[0]], x[v[1]], x[v[2]], x[v[3]]);
        volume += cell_volume_[i];
      }
      v_part_[p] = volume;
      u_part_[p] = -kw_ * (volume - v0_part_[p]) / v0_part_[p];
    }
    // The layer's volume sums the parts' in part order, as boundary_layer_volume sums the V0_P.
    if (layer_v0_) {
#pragma omp single
      {
        layer_v_ = box_volume - std::accumulate(v_part_.begin(), v_part_.end(), 0.0);
        u_part_[n_parts] = -kw_ * (layer_v_ - *layer_v0_) / *layer_v0_;
      }
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t f = 0; f < n_faces; ++f) {
      const Face& face = faces_[f];
      const Vec3 xa = x[face.a];
      const double weight = (u_part_[face.inside] - u_part_[face.outside]) * (1.0 / 6.0);
      face_force_[f] = cross(x[face.b] - xa, x[face.c] - xa) * weight;
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t g = 0; g < n_grains; ++g) {
      Vec3 sum{};
      for (std::int32_t j = grain_begin_[g]; j < grain_begin_[g + 1]; ++j)
        sum += face_force_[grain_faces_[j]];
      forces[g] += sum;
    }
  }
}

double PoreConstraint::max_stiffness_over_mass(std::span<const Vec3> positions,
                                               std::span<const double> inv_mass) const {
  check_size("positions", positions.size(), n_grains_);
  check_size("inverse masses", inv_mass.size(), n_grains_);
  // With h_P = M^(-1/2) g_P and a_P = Kw / V0_P, the mass-scaled stiffness sum_P a_P h_P h_P^T has
  // the nonzero eigenvalues of the part Gram matrix G_PQ = sqrt(a_P a_Q) h_P . h_Q, which
  // Gershgorin bounds by its largest absolute row sum. Parts couple only through shared grains. The
  // geometric term u_P d2V_P/dx2 is left out: |u_P| << Kw. The boundary layer is row n_parts, its
  // gradient at a hull grain minus the hull faces' (V_L = V_box - sum V_P).
  const auto n_parts = static_cast<std::size_t>(mesh_.n_parts) + (layer_v0_ ? 1 : 0);
  auto reference_volume = [&](std::size_t p) {
    return p < v0_part_.size() ? v0_part_[p] : *layer_v0_;
  };
  // h_P,k for every part P whose boundary passes through grain k, from k's faces.
  std::vector<std::int32_t> grain_begin(n_grains_ + 1, 0), entry_grain;
  std::vector<std::pair<std::int32_t, Vec3>> entries;  // (P, h_P,k), grouped by grain k
  for (std::size_t g = 0; g < n_grains_; ++g) {
    const std::size_t first = entries.size();
    auto add = [&](std::int32_t part, const Vec3& gradient) {
      if (static_cast<std::size_t>(part) == n_parts) return;  // the hull, without a layer
      const auto it = std::find_if(entries.begin() + first, entries.end(),
                                   [&](const auto& e) { return e.first == part; });
      if (it == entries.end()) {
        entries.emplace_back(part, gradient);
      } else {
        it->second += gradient;
      }
    };
    if (inv_mass[g] > 0.0) {
      for (std::int32_t j = grain_begin_[g]; j < grain_begin_[g + 1]; ++j) {
        const Face& f = faces_[grain_faces_[j]];
        const Vec3 xa = positions[f.a];
        const Vec3 n = cross(positions[f.b] - xa, positions[f.c] - xa) * (1.0 / 6.0);
        add(f.inside, n);
        add(f.outside, -n);
      }
    }
    for (std::size_t e = first; e < entries.size(); ++e)
      entries[e].second *= std::sqrt(inv_mass[g]);
    entry_grain.resize(entries.size(), static_cast<std::int32_t>(g));
    grain_begin[g + 1] = static_cast<std::int32_t>(entries.size());
  }
  std::vector<std::int32_t> part_begin(n_parts + 1, 0), part_entries(entries.size());
  for (const auto& e : entries) ++part_begin[e.first + 1];
  std::partial_sum(part_begin.begin(), part_begin.end(), part_begin.begin());
  std::vector<std::int32_t> fill(part_begin.begin(), part_begin.end() - 1);
  for (std::size_t e = 0; e < entries.size(); ++e)
    part_entries[fill[entries[e].first]++] = static_cast<std::int32_t>(e);

  std::vector<double> gram(n_parts, 0.0);  // row P of G / sqrt(a_P a_Q), for the touched Q
  std::vector<char> touched(n_parts, 0);
  std::vector<std::int32_t> row_parts;
  double bound = 0.0;
  for (std::size_t p = 0; p < n_parts; ++p) {
    row_parts.clear();
    for (std::int32_t i = part_begin[p]; i < part_begin[p + 1]; ++i) {
      const std::int32_t e = part_entries[i];
      const std::int32_t g = entry_grain[e];
      for (std::int32_t j = grain_begin[g]; j < grain_begin[g + 1]; ++j) {
        const std::int32_t q = entries[j].first;
        if (!touched[q]) {
          touched[q] = 1;
          row_parts.push_back(q);
        }
        gram[q] += dot(entries[e].second, entries[j].second);
      }
    }
    double row = 0.0;
    for (const std::int32_t q : row_parts) {
      row += kw_ / std::sqrt(reference_volume(p) * reference_volume(q)) * std::abs(gram[q]);
      gram[q] = 0.0;
      touched[q] = 0;
    }
    bound = std::max(bound, row);
  }
  return bound;
}

std::size_t PoreConstraint::inverted_cells() const {
  return static_cast<std::size_t>(
      std::count_if(cell_volume_.begin(), cell_volume_.end(), [](double v) { return v <= 0.0; }));
}

double PoreConstraint::energy() const {
  auto stored = [&](double v, double v0) { return kw_ * (v - v0) * (v - v0) / (2.0 * v0); };
  double e = 0.0;
  for (std::size_t p = 0; p < v0_part_.size(); ++p) e += stored(v_part_[p], v0_part_[p]);
  return layer_v0_ ? e + stored(layer_v_, *layer_v0_) : e;
}

double PoreConstraint::relative_volume_change() const {
  const double v = std::accumulate(v_part_.begin(), v_part_.end(), 0.0);
  const double v0 = std::accumulate(v0_part_.begin(), v0_part_.end(), 0.0);
  return v / v0 - 1.0;
}

double PoreConstraint::pressure_volume_sum() const {
  return cells_pressure_volume_sum() + layer_pressure() * layer_v_;
}

double PoreConstraint::cells_pressure_volume_sum() const {
  double uv = 0.0;
  for (std::size_t p = 0; p < v_part_.size(); ++p) uv += u_part_[p] * v_part_[p];
  return uv;
}

}  // namespace quicksand::pore
