// The only door to CGAL: its Delaunay costs about 25 s and 1 GB to compile, so it lives in one
// translation unit (triangulation.cpp) behind this function.
#pragma once

#include <span>
#include <vector>

#include "engine/pore/pore_mesh.hpp"

namespace quicksand::pore {

// Every finite cell of the Delaunay triangulation of `centres` (distinct, finite points), vertices
// given as indices into `centres` and ordered with positive orientation under exact predicates.
// Throws std::invalid_argument when the points span less than three dimensions.
std::vector<Cell> delaunay_cells(std::span<const Vec3> centres);

}  // namespace quicksand::pore
