// Face adjacency of the pore cells: the graph METIS partitions and whose part boundaries carry the
// pore forces.
#pragma once

#include <span>
#include <vector>

#include "engine/pore/pore_mesh.hpp"

namespace quicksand::pore {

inline constexpr std::int32_t kHull = -1;

// neighbours[c][k]: the cell across the face of c opposite its corner k, or kHull. Throws
// std::invalid_argument if a face is shared by more than two cells (not a triangulation).
std::vector<Cell> face_neighbours(std::span<const Cell> cells);

}  // namespace quicksand::pore
