// Where the pore water's stiffest mode lives, which sets the wet time step (issue: the wet dt
// falls with the sample's size):
//   quicksand_pore_stiffness_profile PACKING [Nc] [Kw] [layer]
// (`layer`: the wall cells' water in the boundary layer, as [pore_water] wall_cells = "layer").
// On the packing's centres (at rest: u = 0, so the pore stiffness is K = sum_P Kw/V0_P g_P g_P^T,
// g_P = dV_P/dx, exactly), with the boundary layer in the packing's box, it prints
// - the Gershgorin bound the engine uses (PoreConstraint::max_stiffness_over_mass) and the dry
//   contacts' omega^2 (stable_step), so the ratio of wet to dry dt_crit;
// - the largest eigenvalue of M^-1 K by power iteration, K v from central differences of the
//   constraint's own forces (F(x + e v) - F(x - e v) = -2 e K v to O(e^2));
// - where that mode is: its weight on hull grains (a face on the mesh's hull) and on the five
//   grains that carry most of it, and the parts with the largest own stiffness a_P |h_P|^2
//   (h_P = M^-1/2 g_P): hull or interior, V0_P against the mean part, their smallest cell.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/grains.hpp"
#include "engine/core/material.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/stability.hpp"
#include "engine/pore/pore_constraint.hpp"
#include "engine/scene/packing_file.hpp"

using quicksand::Vec3;
namespace pore = quicksand::pore;

namespace {

struct Problem {
  std::vector<Vec3> x0;
  std::vector<double> inv_mass;
  double box_volume = 0.0;
  Vec3 box_lo, box_hi;
};

// K v for the constraint at x0 (where u = 0), by central differences of its forces.
std::vector<Vec3> stiffness_times(pore::PoreConstraint& pc, const Problem& p, const std::vector<Vec3>& v) {
  double scale = 0.0;
  for (const Vec3& a : v) scale = std::max(scale, norm(a));
  const double e = 1e-9 / scale;  // a nanometre at most: the O(e^2) term is 1e-12 of K v
  std::vector<Vec3> plus(p.x0.size()), minus(p.x0.size()), fp(p.x0.size()), fm(p.x0.size());
  for (std::size_t i = 0; i < p.x0.size(); ++i) {
    plus[i] = p.x0[i] + e * v[i];
    minus[i] = p.x0[i] - e * v[i];
  }
  pc.add_forces(plus, p.box_volume, fp);
  pc.add_forces(minus, p.box_volume, fm);
  std::vector<Vec3> kv(p.x0.size());
  for (std::size_t i = 0; i < kv.size(); ++i) kv[i] = (-0.5 / e) * (fp[i] - fm[i]);
  return kv;
}

// The largest eigenvalue of M^-1/2 K M^-1/2 (= of M^-1 K) and its eigenvector w = M^1/2 v.
double power_iteration(pore::PoreConstraint& pc, const Problem& p, std::vector<Vec3>& w, int iterations) {
  const std::size_t n = p.x0.size();
  w.assign(n, Vec3{1.0, 0.7, 0.4});
  double lambda = 0.0;
  for (int it = 0; it < iterations; ++it) {
    double norm2 = 0.0;
    for (const Vec3& a : w) norm2 += dot(a, a);
    for (Vec3& a : w) a = (1.0 / std::sqrt(norm2)) * a;
    std::vector<Vec3> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = std::sqrt(p.inv_mass[i]) * w[i];
    const std::vector<Vec3> kv = stiffness_times(pc, p, v);
    double rayleigh = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 next = std::sqrt(p.inv_mass[i]) * kv[i];
      rayleigh += dot(w[i], next);
      w[i] = next;
    }
    lambda = rayleigh;
  }
  return lambda;
}

// g_P at every grain of part P: the cells' dV/dx_k summed (tetrahedron a b c d: dV/dd = (b-a) x (c-a) / 6).
void part_gradients(const pore::PoreMesh& mesh, const std::vector<Vec3>& x,
                    std::vector<std::vector<std::pair<std::int32_t, Vec3>>>& by_part) {
  by_part.assign(static_cast<std::size_t>(mesh.n_parts), {});
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const pore::Cell& k = mesh.cells[c];
    auto& entries = by_part[static_cast<std::size_t>(mesh.part[c])];
    for (int v = 0; v < 4; ++v) {
      // The face opposite vertex v, oriented so that its normal points away from v.
      const int a = (v + 1) % 4, b = (v + 2) % 4, d = (v + 3) % 4;
      Vec3 n = (1.0 / 6.0) * cross(x[k[b]] - x[k[a]], x[k[d]] - x[k[a]]);
      if (dot(n, x[k[v]] - x[k[a]]) < 0.0) n = -1.0 * n;
      const auto it = std::find_if(entries.begin(), entries.end(), [&](const auto& e) { return e.first == k[v]; });
      if (it == entries.end()) entries.emplace_back(k[v], n);
      else it->second += n;
    }
  }
}

// Grains with a face on the mesh's hull: faces that belong to one cell only.
std::vector<char> hull_grains(const pore::PoreMesh& mesh, std::size_t n) {
  std::vector<std::array<std::int32_t, 3>> faces;
  for (const pore::Cell& k : mesh.cells)
    for (int v = 0; v < 4; ++v) {
      std::array<std::int32_t, 3> f{k[(v + 1) % 4], k[(v + 2) % 4], k[(v + 3) % 4]};
      std::sort(f.begin(), f.end());
      faces.push_back(f);
    }
  std::sort(faces.begin(), faces.end());
  std::vector<char> hull(n, 0);
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i;
    while (j < faces.size() && faces[j] == faces[i]) ++j;
    if (j - i == 1)
      for (std::int32_t g : faces[i]) hull[static_cast<std::size_t>(g)] = 1;
    i = j;
  }
  return hull;
}

void profile(const Problem& p, const std::vector<double>& radius, double nc, double kw, bool wall_cells_in_layer) {
  quicksand::Grains g;
  for (std::size_t i = 0; i < p.x0.size(); ++i) g.add(static_cast<std::int64_t>(i), p.x0[i], radius[i], 3000.0);
  const quicksand::Box box = quicksand::Box::around(p.box_lo, p.box_hi);
  pore::MeshReport report;
  const pore::PoreMesh mesh = pore::build_pore_mesh(
      p.x0, nc, 1, &report, wall_cells_in_layer ? quicksand::wall_grains(g, box) : std::vector<std::uint8_t>{});
  if (wall_cells_in_layer)
    std::printf("  (%zu wall cells and %zu cut off by them left to the boundary layer)\n", report.wall_cells_left_out,
                report.cut_off_cells_left_out);
  pore::PoreConstraint pc(mesh, kw, p.x0.size(), pore::PoreConstraint::boundary_layer_volume(mesh, p.box_volume));
  quicksand::Material m;  // Table I: kn = kt = 1e6, beta 0.12 set below
  m.kn = m.kt = 1e6;
  m.rolling_stiffness = 0.12;
  const double dry = quicksand::stable_step(g, m).omega2_contacts;
  const double bound = pc.max_stiffness_over_mass(p.x0, p.inv_mass);
  std::vector<Vec3> w;
  const double lambda = power_iteration(pc, p, w, 60);
  std::printf("Nc = %g, Kw = %g Pa: %zu cells, %d parts, %zu slivers\n", nc, kw, report.n_cells, report.n_parts,
              report.n_slivers);
  std::printf("  dry omega^2 %.3e; pore bound %.3e (%.2f x dry), power iteration %.3e (%.2f x dry; bound / true %.2f)\n",
              dry, bound, bound / dry, lambda, lambda / dry, bound / lambda);
  std::printf("  wet / dry dt_crit: %.3f with the bound, %.3f with the true eigenvalue\n",
              std::sqrt(dry / (dry + bound)), std::sqrt(dry / (dry + lambda)));

  const std::vector<char> hull = hull_grains(mesh, p.x0.size());
  double on_hull = 0.0, total = 0.0;
  std::vector<std::pair<double, std::size_t>> weight;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double a = dot(w[i], w[i]);
    total += a;
    if (hull[i]) on_hull += a;
    weight.emplace_back(a, i);
  }
  std::sort(weight.rbegin(), weight.rend());
  const std::size_t n_hull = static_cast<std::size_t>(std::count(hull.begin(), hull.end(), 1));
  std::printf("  the stiffest mode: %.1f%% of its weight on the %zu hull grains (%.1f%% of the grains); top 5 grains carry %.1f%%\n",
              100.0 * on_hull / total, n_hull, 100.0 * double(n_hull) / double(hull.size()),
              100.0 * (weight[0].first + weight[1].first + weight[2].first + weight[3].first + weight[4].first) / total);

  std::vector<int> incident(p.x0.size(), 0);
  for (const pore::Cell& k : mesh.cells)
    for (std::int32_t v : k) ++incident[static_cast<std::size_t>(v)];
  for (std::size_t k = 0; k < 5; ++k) {
    const std::size_t i = weight[k].second;
    double wall = 1e300;
    for (int a = 0; a < 3; ++a) wall = std::min({wall, p.x0[i][a] - p.box_lo[a], p.box_hi[a] - p.x0[i][a]});
    std::printf("    grain %6zu: %.1f%% of the mode, %s, radius %.3f mm, centre %.3f mm from a wall, in %d cells\n", i,
                100.0 * weight[k].first / total, hull[i] ? "hull    " : "interior", 1e3 * radius[i], 1e3 * wall,
                incident[i]);
  }

  std::vector<std::vector<std::pair<std::int32_t, Vec3>>> by_part;
  part_gradients(mesh, p.x0, by_part);
  std::vector<double> v0_part(static_cast<std::size_t>(mesh.n_parts), 0.0), min_cell(v0_part.size(), 1e300);
  std::vector<int> cells(v0_part.size(), 0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const auto q = static_cast<std::size_t>(mesh.part[c]);
    v0_part[q] += mesh.reference_volume[c];
    min_cell[q] = std::min(min_cell[q], mesh.reference_volume[c]);
    ++cells[q];
  }
  const double mean_part = std::accumulate(v0_part.begin(), v0_part.end(), 0.0) / double(v0_part.size());
  const double mean_cell = mean_part * double(v0_part.size()) / double(mesh.cells.size());
  std::vector<std::pair<double, std::size_t>> own;
  for (std::size_t q = 0; q < by_part.size(); ++q) {
    double h2 = 0.0;
    for (const auto& [grain, gradient] : by_part[q]) h2 += dot(gradient, gradient) * p.inv_mass[grain];
    own.emplace_back(kw / v0_part[q] * h2, q);
  }
  std::sort(own.rbegin(), own.rend());
  std::printf("  parts by their own stiffness a_P |h_P|^2 (x dry omega^2): hull?, V0_P / mean part, cells, smallest cell V0 / mean cell\n");
  for (std::size_t k = 0; k < std::min<std::size_t>(8, own.size()); ++k) {
    const std::size_t q = own[k].second;
    bool touches_hull = false;
    for (const auto& e : by_part[q]) touches_hull |= hull[static_cast<std::size_t>(e.first)] != 0;
    std::printf("    part %5zu: %.2f  %s  %.3f  %3d  %.2e\n", q, own[k].first / dry, touches_hull ? "hull    " : "interior",
                v0_part[q] / mean_part, cells[q], min_cell[q] / mean_cell);
  }
  double interior_max = 0.0;
  for (const auto& [value, q] : own) {
    bool touches_hull = false;
    for (const auto& e : by_part[q]) touches_hull |= hull[static_cast<std::size_t>(e.first)] != 0;
    if (!touches_hull) interior_max = std::max(interior_max, value);
  }
  std::printf("  the stiffest interior part: %.2f x dry\n", interior_max / dry);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s PACKING [Nc, default 33] [Kw, Pa, default 1e7] [layer]\n", argv[0]);
    return 2;
  }
  try {
    const quicksand::PackingFile packing = quicksand::read_packing(argv[1]);
    if (!packing.box) throw std::runtime_error(std::string(argv[1]) + ": the header gives no box (Lx= Ly= Lz=)");
    Problem p;
    std::vector<double> radius;
    for (const auto& g : packing.grains) {
      p.x0.push_back(g.position);
      radius.push_back(g.radius);
      p.inv_mass.push_back(1.0 / (3000.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(g.radius, 3)));
    }
    p.box_volume = packing.box->x * packing.box->y * packing.box->z;
    p.box_hi = *packing.box;  // walls at 0 and L (the packing format)
    std::printf("%s: %zu grains\n", argv[1], p.x0.size());
    const bool layer = argc > 4 && std::string(argv[4]) == "layer";
    profile(p, radius, argc > 2 ? std::atof(argv[2]) : 33.0, argc > 3 ? std::atof(argv[3]) : 1e7, layer);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
