// Signed volume of a tetrahedron and the orientation of its faces (docs/physics.md section 3).
#pragma once

#include <array>

#include "engine/core/vec3.hpp"

namespace quicksand::pore {

// Positive when x3 lies on the side of the plane (x0, x1, x2) that (x1 - x0) x (x2 - x0) points to:
// CGAL's POSITIVE orientation.
inline double tet_volume(const Vec3& x0, const Vec3& x1, const Vec3& x2, const Vec3& x3) {
  // A multiplication, not a division by 6: this runs for every cell every step (both the
  // reference and the current volumes use it, so a part is at exactly V0 where it was built).
  return dot(x1 - x0, cross(x2 - x0, x3 - x0)) * (1.0 / 6.0);
}

// For corner k, the other three corners (a, b, c) such that (k, a, b, c) is an even permutation
// of (0, 1, 2, 3): the cell's volume is tet_volume(x_k, x_a, x_b, x_c), and (a, b, c) seen from k
// is clockwise, so the face's outward area normal is (x_b - x_a) x (x_c - x_a) / 2. Hence
// dV/dx_k = n_k / 6 with n_k = (x_c - x_a) x (x_b - x_a), twice the area normal pointing towards k
// (the consistent form of the paper's Eq. 17).
inline constexpr std::array<std::array<int, 3>, 4> kOppositeFace = {
    {{1, 2, 3}, {0, 3, 2}, {3, 0, 1}, {2, 1, 0}}};

}  // namespace quicksand::pore
