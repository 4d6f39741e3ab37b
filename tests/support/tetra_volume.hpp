// A tetrahedron's signed volume as an Eigen determinant, independent of the engine's tet_volume:
// the reference the pore tests and the acceptance test measure the cells against.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "engine/core/vec3.hpp"
#include "engine/pore/pore_mesh.hpp"

namespace quicksand::test {

inline double det_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  Eigen::Matrix3d m;
  m << b.x - a.x, c.x - a.x, d.x - a.x,  //
      b.y - a.y, c.y - a.y, d.y - a.y,   //
      b.z - a.z, c.z - a.z, d.z - a.z;
  return m.determinant() / 6.0;
}

inline double det_volume(const std::vector<Vec3>& x, const pore::Cell& c) {
  return det_volume(x[c[0]], x[c[1]], x[c[2]], x[c[3]]);
}

}  // namespace quicksand::test
