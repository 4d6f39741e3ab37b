// Times the pore mesh build (Delaunay + METIS) and the per-step forces on a packing file:
//   quicksand_pore_build_timing PACKING [Kw]
// for Nc = 33 (the paper's default) and Nc = 3 (its sensitivity case).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <numbers>
#include <random>
#include <vector>

#include "engine/scene/packing_file.hpp"
#include "engine/pore/pore_constraint.hpp"

using quicksand::Vec3;
namespace pore = quicksand::pore;

namespace {

// Median wall time of `calls` calls of add_forces, in ms.
double median_add_forces_ms(pore::PoreConstraint& pc, const std::vector<Vec3>& x, int threads,
                            int calls) {
  omp_set_num_threads(threads);
  std::vector<Vec3> f(x.size());
  std::vector<double> ms;
  for (int i = 0; i < calls; ++i) {
    const auto t = std::chrono::steady_clock::now();
    pc.add_forces(x, /*box_volume=*/0.0, f);  // hull-only: no layer reads it
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count());
  }
  std::nth_element(ms.begin(), ms.begin() + calls / 2, ms.end());
  return ms[calls / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s PACKING [Kw, Pa, default 1e7]\n", argv[0]);
    return 2;
  }
  try {
    const double kw = argc > 2 ? std::atof(argv[2]) : 1e7;
    const quicksand::PackingFile packing = quicksand::read_packing(argv[1]);
    std::vector<Vec3> x0;
    std::vector<double> inv_mass;
    for (const auto& g : packing.grains) {
      x0.push_back(g.position);
      inv_mass.push_back(1.0 / (3000.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(g.radius, 3)));
    }
    // Positions moved by up to 1e-3 of the smallest radius, so the parts carry pressure.
    std::vector<Vec3> x = x0;
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-4.5e-7, 4.5e-7);
    for (Vec3& p : x) p += Vec3{u(rng), u(rng), u(rng)};

    std::printf("%s: %zu grains, Kw = %g Pa, %d OpenMP threads available\n", argv[1], x0.size(), kw,
                omp_get_max_threads());
    for (const double nc : {33.0, 3.0}) {
      pore::MeshReport r;
      const pore::PoreMesh mesh = pore::build_pore_mesh(x0, nc, 1, &r);
      pore::PoreConstraint pc(mesh, kw, x0.size());
      std::printf(
          "Nc = %g: triangulation %.3f s, partition %.3f s (total %.3f s); %zu cells, %zu slivers "
          "(V0 < %g mean), smallest |V0|/mean %.3g; %d parts, cells per part %.2f +- %.2f; "
          "%zu fragments moved, %zu tiny parts merged\n",
          nc, r.triangulation_seconds, r.partition_seconds,
          r.triangulation_seconds + r.partition_seconds, r.n_cells, r.n_slivers,
          pore::kSliverFraction, r.min_relative_volume, r.n_parts, r.cells_per_part_mean,
          r.cells_per_part_std, r.fragments_moved, r.tiny_parts_merged);
      for (const int threads : {1, 2}) {
        std::printf("  add_forces, %d thread(s): median %.3f ms over 200 calls\n", threads,
                    median_add_forces_ms(pc, x, threads, 200));
      }
      const double omega2 = pc.max_stiffness_over_mass(x, inv_mass);
      std::printf("  pore omega^2 bound %.3g 1/s^2 (dt limit 2/omega = %.3g s); energy %.3g J\n",
                  omega2, 2.0 / std::sqrt(omega2), pc.energy());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pore_build_timing: %s\n", e.what());
    return 1;
  }
  return 0;
}
