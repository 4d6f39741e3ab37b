// Grouping of the pore cells into parts (docs/physics.md section 3, step 2): METIS, or one cell per
// part; then repairs, so every part is face-connected and has V0_P > 0.
#pragma once

#include <span>
#include <vector>

#include "engine/pore/pore_mesh.hpp"

namespace quicksand::pore {

struct Partition {
  std::vector<std::int32_t> part;  // per cell, parts numbered by their first cell
  std::int32_t n_parts = 0;
  std::size_t fragments_moved = 0;
  std::size_t tiny_parts_merged = 0;
};

// `neighbours` from face_neighbours(); the cell graph must be connected (a Delaunay mesh is).
// cells_per_part > 1: METIS_PartGraphRecursive into round(n_cells / cells_per_part) parts with
// METIS_OPTION_SEED = seed (partition.cpp says why not k-way). cells_per_part == 1 (or close enough
// that round() gives n_cells parts): one part per cell.
// Then any disconnected piece of a part joins the neighbouring part it shares most faces with, and
// any part with V0_P < kSliverFraction * mean cell V0 joins its largest neighbouring part.
Partition partition_cells(std::span<const Cell> neighbours,
                          std::span<const double> reference_volume, double cells_per_part,
                          int seed);

// A remesh's parts (docs/physics.md section 3, "Remeshing"): `part` per cell the part it inherits
// (an old part's index in [0, n_parts), or -1 where no old part covers the cell, which then takes
// a face neighbour's, the one it shares most faces with), then the same repairs as
// partition_cells: disconnected pieces join a neighbour, tiny parts merge, parts renumbered in
// order of their first cell, empty ones dropped.
Partition inherit_partition(std::span<const Cell> neighbours, std::span<const double> reference_volume,
                            std::vector<std::int32_t> part, std::int32_t n_parts);

}  // namespace quicksand::pore
