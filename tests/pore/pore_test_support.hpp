// Point sets and reference computations shared by the pore tests (volumes: tetra_volume.hpp).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "engine/scene/packing_file.hpp"
#include "engine/pore/pore_mesh.hpp"
#include "engine/core/vec3.hpp"
#include "exception_message.hpp"
#include "tetra_volume.hpp"

namespace quicksand::pore::test {

using quicksand::test::det_volume;

// V_P of every part at positions x.
inline std::vector<double> part_volumes(const PoreMesh& mesh, const std::vector<Vec3>& x) {
  std::vector<double> v(static_cast<std::size_t>(mesh.n_parts), 0.0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c)
    v[mesh.part[c]] += det_volume(x, mesh.cells[c]);
  return v;
}

// E_w = sum_P Kw (V_P - V0_P)^2 / (2 V0_P) (docs/physics.md section 3).
inline double pore_energy(const PoreMesh& mesh, const std::vector<Vec3>& x, double kw) {
  std::vector<double> v0(static_cast<std::size_t>(mesh.n_parts), 0.0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) v0[mesh.part[c]] += mesh.reference_volume[c];
  const std::vector<double> v = part_volumes(mesh, x);
  double e = 0.0;
  for (std::size_t p = 0; p < v.size(); ++p)
    e += kw * (v[p] - v0[p]) * (v[p] - v0[p]) / (2.0 * v0[p]);
  return e;
}

// The boundary layer's E_L = Kw (V_L - V0_L)^2 / (2 V0_L), V_L = box_volume - sum of the cells'.
inline double layer_energy(const PoreMesh& mesh, const std::vector<Vec3>& x, double kw,
                           double box_volume, double v0_layer) {
  double cells = 0.0;
  for (const double v : part_volumes(mesh, x)) cells += v;
  const double dv = box_volume - cells - v0_layer;
  return kw * dv * dv / (2.0 * v0_layer);
}

// n points in the unit cube, no two closer than min_distance (rejection sampling, fixed seed).
inline std::vector<Vec3> random_points(std::size_t n, double min_distance, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> x;
  while (x.size() < n) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    bool free = true;
    for (const Vec3& q : x) free = free && norm2(p - q) >= min_distance * min_distance;
    if (free) x.push_back(p);
  }
  return x;
}

// Each point moved by a uniform random offset in [-amplitude, amplitude]^3.
inline std::vector<Vec3> jiggled(std::vector<Vec3> x, double amplitude, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  for (Vec3& p : x) p += Vec3{u(rng), u(rng), u(rng)};
  return x;
}

// Grain centres of the 2000-grain benchmark packing (copied from the peers' benchmark).
inline std::vector<Vec3> packing2000() {
  std::vector<Vec3> x;
  for (const PackedGrain& g :
       read_packing(std::string(QUICKSAND_TEST_DATA) + "/packing5k_2000.txt").grains) {
    x.push_back(g.position);
  }
  return x;
}

using quicksand::test::message_of;

}  // namespace quicksand::pore::test
