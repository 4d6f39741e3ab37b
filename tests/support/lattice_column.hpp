// The column of the drainage tests (Terzaghi's consolidation, the permeameter) and of
// bench/network_consolidation.cpp and bench/dem_consolidation.cpp, and Terzaghi's solution they hold it to: a face-centred cubic lattice of 2592 equal grains (6 x 6 x 18
// cells, 25 mm tall), its contacts pressed 2e-5 of a diameter, so that no grain is a rattler (on a
// random packing the rattlers move volume between the parts at no cost and the pressure spreads
// 4-6 times faster than the water flows: docs/physics.md section 3). Jittered by 1e-9 m to break
// the lattice's Delaunay ties.
#pragma once

#include <cmath>
#include <filesystem>
#include <numbers>
#include <fstream>
#include <vector>

#include "engine/core/random.hpp"
#include "engine/core/vec3.hpp"

namespace quicksand::test {

struct LatticeColumn {
  std::vector<Vec3> centres;
  double radius = 0.5e-3;  // m
  Vec3 box;                // the walls' extent, m
};

inline LatticeColumn fcc_column() {
  LatticeColumn column;
  const double r = column.radius, a = 2.0 * r * std::sqrt(2.0) * (1.0 - 2e-5);
  const int n[3] = {6, 6, 18};
  for (int axis = 0; axis < 3; ++axis) column.box[axis] = (n[axis] - 0.5) * a + 2 * r - 2e-8;
  Rng jitter(1);
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int k = 0; k < n[2]; ++k)
        for (const auto& b : basis) {
          const double x = (i + b[0]) * a + r + jitter.uniform(-1e-9, 1e-9);
          const double y = (j + b[1]) * a + r + jitter.uniform(-1e-9, 1e-9);
          column.centres.push_back({x, y, (k + b[2]) * a + r + jitter.uniform(-1e-9, 1e-9)});
        }
  return column;
}

// The column as a packing file (docs/scenes.md: a header with the box, then x y z r per grain).
inline void write_packing(const LatticeColumn& column, const std::filesystem::path& file) {
  std::ofstream out(file);
  out.precision(17);
  out << "# Lx=" << column.box.x << " Ly=" << column.box.y << " Lz=" << column.box.z << " N=" << column.centres.size()
      << "\n";
  for (const Vec3& c : column.centres) out << c.x << " " << c.y << " " << c.z << " " << column.radius << "\n";
}

// Terzaghi's degree of consolidation of a layer drained at one face, at the time factor tv.
inline double terzaghi_degree(double tv) {
  double rest = 0.0;
  for (int m = 0; m < 200; ++m) {
    const double big_m = std::numbers::pi * (2 * m + 1) / 2;
    rest += 2.0 / (big_m * big_m) * std::exp(-big_m * big_m * tv);
  }
  return 1.0 - rest;
}

}  // namespace quicksand::test
