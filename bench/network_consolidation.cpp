// The pore water's flow network alone, on a rigid skeleton (every part at its reference volume,
// no grain moving), against Terzaghi's consolidation and a permeameter: its own error, apart from
// the DEM's (the load's rise, the rattlers, the servo), in a second:
//   quicksand_network_consolidation [--packing FILE] [--cells-per-part 8] [--seed 0] [--whole-hull]
// Without --packing, the lattice column of the drainage tests (tests/support/lattice_column.hpp).
// The mesh is the one a run draining through its z walls builds (the flat cells along them
// partitioned apart, joined to their neighbours' parts and out of the network's geometry), or with
// --whole-hull the whole hull-only mesh as an undrained run builds it.
// It prints
// - consolidation: every part at u = 1 Pa, the top wall drained (u = 0), the others sealed,
//   stepped by the engine's Drainage (backward Euler) with Kw = 1 Pa and a mobility of 1 m^2/(Pa s),
//   so c_v = 1 m^2/s; U = 1 - (the parts' V0-weighted mean u) against Terzaghi's at T_v = t / H^2,
//   H the centres' height (outside the hull-only mesh the water drains freely);
// - steady flow from the bottom wall at 1 Pa to the top at 0: the parts' pressures in 12 layers of
//   the height against the continuum's straight line (their V0-weighted means);
// - the drained top's parts: their V0 over the cross-section (how thin they are) against a mean
//   part's side.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/grains.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/walls.hpp"
#include "engine/pore/drainage.hpp"
#include "engine/pore/pore_mesh.hpp"
#include "engine/scene/packing_file.hpp"
#include "lattice_column.hpp"

using quicksand::Vec3;
namespace pore = quicksand::pore;

namespace {

constexpr std::uint8_t kBottom = 1u << 4, kTop = 1u << 5;  // walls z_min, z_max

// The mesh with the cells the network takes its geometry from (empty: all).
struct Network {
  const pore::PoreMesh& mesh;
  const std::vector<Vec3>& x;
  std::vector<char> cells;
  pore::FlowNetwork flow(std::uint8_t drained, const std::array<double, 6>& pressure = {}) const {
    return pore::flow_network(mesh, x, 1.0, drained, false, pressure, cells);
  }
};

std::vector<double> part_volumes(const pore::PoreMesh& mesh) {
  std::vector<double> v0(static_cast<std::size_t>(mesh.n_parts), 0.0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) v0[mesh.part[c]] += mesh.reference_volume[c];
  return v0;
}

std::vector<double> part_heights(const pore::PoreMesh& mesh, const std::vector<Vec3>& x, const std::vector<double>& v0) {
  std::vector<double> z(v0.size(), 0.0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const pore::Cell& v = mesh.cells[c];
    z[mesh.part[c]] += mesh.reference_volume[c] * 0.25 * (x[v[0]].z + x[v[1]].z + x[v[2]].z + x[v[3]].z);
  }
  for (std::size_t p = 0; p < z.size(); ++p) z[p] /= v0[p];
  return z;
}

double weighted_mean(const std::vector<double>& u, const std::vector<double>& v0) {
  double sum = 0.0, volume = 0.0;
  for (std::size_t p = 0; p < u.size(); ++p) {
    sum += v0[p] * u[p];
    volume += v0[p];
  }
  return sum / volume;
}

void consolidation(const Network& n, const std::vector<double>& v0, double height) {
  pore::Drainage drainage(n.flow(kTop), v0, 1.0);
  std::vector<double> water(v0.size()), u(v0.size());
  for (std::size_t p = 0; p < v0.size(); ++p) water[p] = 2.0 * v0[p];  // u = Kw (W - V) / V0 = 1 Pa
  const double step_tv = 1e-4;
  std::printf("consolidation (network alone), U / U_Terzaghi:\n");
  std::int64_t done = 0;
  for (const double tv : {0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0}) {
    for (; static_cast<double>(done) * step_tv < tv - 1e-12; ++done) drainage.step(v0, water, u, step_tv * height * height);
    const double degree = 1.0 - weighted_mean(u, v0);
    const double terzaghi = quicksand::test::terzaghi_degree(tv);
    std::printf("  T_v = %4.2f: U = %.4f, Terzaghi %.4f, ratio %.4f\n", tv, degree, terzaghi, degree / terzaghi);
  }
}

void permeameter(const Network& n, const std::vector<double>& v0, double low, double height) {
  pore::Drainage drainage(n.flow(kBottom | kTop, {0, 0, 0, 0, 1.0, 0}), v0, 1.0);
  std::vector<double> water(v0), u(v0.size());
  // A step a million drainage times long: the steady state to 1e-6.
  for (int k = 0; k < 3; ++k) drainage.step(v0, water, u, 1e6 * height * height);
  const std::vector<double> z = part_heights(n.mesh, n.x, v0);
  constexpr int kLayers = 12;
  std::vector<double> sum(kLayers, 0.0), volume(kLayers, 0.0), at(kLayers, 0.0);
  for (std::size_t p = 0; p < v0.size(); ++p) {
    const int layer = std::clamp(static_cast<int>((z[p] - low) / height * kLayers), 0, kLayers - 1);
    sum[layer] += v0[p] * u[p];
    volume[layer] += v0[p];
    at[layer] += v0[p] * (z[p] - low) / height;
  }
  std::printf("steady flow, 1 Pa at the bottom, 0 at the top: the layers' pressures against the line\n");
  for (int k = 0; k < kLayers; ++k) {
    const double h = at[k] / volume[k], mean = sum[k] / volume[k];
    std::printf("  z / H = %.3f: u = %.4f Pa, the line %.4f, off %+.4f\n", h, mean, 1.0 - h, mean - (1.0 - h));
  }
}

// Thin parts along the drained face would resist more than their share: the parts with a drained
// hull face, their V0 summed over the hull's cross-section, against a mean part's side.
void top_parts(const Network& n, const std::vector<double>& v0, double cross_section) {
  const pore::FlowNetwork network = n.flow(kTop);
  double volume = 0.0, all = 0.0;
  for (const pore::FlowNetwork::Outlet& o : network.outlets) volume += v0[o.part];
  for (const double v : v0) all += v;
  std::printf("the drained top: %zu parts, %.4g m thick (their V0 over the cross-section); a mean part %.4g m "
              "across (the cube root of its V0)\n",
              network.outlets.size(), volume / cross_section, std::cbrt(all / static_cast<double>(v0.size())));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The pore water's flow network alone against Terzaghi's consolidation and a permeameter"};
  std::string packing;
  double cells_per_part = 8.0;
  int seed = 0;
  bool whole_hull = false;
  app.add_option("--packing", packing, "a packing file with its box (default: the drainage tests' lattice column)");
  app.add_option("--cells-per-part", cells_per_part, "Nc")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "the METIS seed");
  app.add_flag("--whole-hull", whole_hull,
               "the whole hull-only mesh, its cells along the drained walls in the partition and the network (as before 2026-12-24)");
  CLI11_PARSE(app, argc, argv);
  try {
    quicksand::Grains grains;
    Vec3 box;
    if (packing.empty()) {
      const quicksand::test::LatticeColumn column = quicksand::test::fcc_column();
      for (const Vec3& c : column.centres) grains.add(static_cast<std::int64_t>(grains.size()), c, column.radius, 1.0);
      box = column.box;
    } else {
      const quicksand::PackingFile file = quicksand::read_packing(packing);
      if (!file.box) throw std::runtime_error(packing + ": no box in its header (# Lx=... Ly=... Lz=...): the drained walls are its faces");
      for (const quicksand::PackedGrain& g : file.grains) grains.add(static_cast<std::int64_t>(grains.size()), g.position, g.radius, 1.0);
      box = *file.box;
    }
    const std::vector<Vec3>& x = grains.position;
    // As a run draining through its z walls builds it (PoreWaterTerm::build).
    const std::vector<std::uint8_t> along = quicksand::wall_grains(grains, quicksand::Box::around({0, 0, 0}, box),
                                                                   quicksand::kDrainedWallReach, kBottom | kTop);
    pore::MeshReport report;
    const pore::PoreMesh mesh = whole_hull ? pore::build_pore_mesh(x, cells_per_part, seed, &report)
                                           : pore::build_pore_mesh(x, cells_per_part, seed, &report, along,
                                                                   pore::WallCells::joined);
    const Network network{mesh, x, whole_hull ? std::vector<char>{} : pore::kept_cells(mesh.cells, along)};
    const std::vector<double> v0 = part_volumes(mesh);
    Vec3 lo = x[0], hi = x[0];  // the hull's extent
    for (const Vec3& p : x)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    const double height = hi.z - lo.z;
    std::printf("%zu grains, %zu cells (%zu slivers; %zu along the z walls joined to their neighbours' parts), %d "
                "parts, H = %.5g m\n",
                x.size(), report.n_cells, report.n_slivers, report.wall_cells_joined, mesh.n_parts, height);
    consolidation(network, v0, height);
    permeameter(network, v0, lo.z, height);
    top_parts(network, v0, (hi.x - lo.x) * (hi.y - lo.y));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "quicksand_network_consolidation: %s\n", e.what());
    return 2;
  }
  return 0;
}
