// The pore mesh of docs/physics.md section 3: Delaunay cells of the grain centres, grouped into parts,
// with each cell's reference volume. Plain data, so a checkpoint stores it and a restart restores
// it without rebuilding (a rebuild would act as a drainage event).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/core/vec3.hpp"

namespace quicksand::pore {

using Cell = std::array<std::int32_t, 4>;  // grain indices

struct PoreMesh {
  // Vertices in canonical order: ascending, with the last two swapped where that is needed to keep
  // the Delaunay orientation, so reference_volume > 0 wherever the cell is not degenerate. Cells
  // are sorted by their sorted vertex tuple.
  std::vector<Cell> cells;
  std::vector<std::int32_t> part;        // per cell, in [0, n_parts)
  std::vector<double> reference_volume;  // V0 per cell, m^3, signed
  std::int32_t n_parts = 0;
};

// A cell is a sliver when V0 < kSliverFraction * (mean V0): flat hull cells and lattice ties.
// Slivers are kept (docs/physics.md section 3); with Nc = 1 such a cell joins a neighbour's part.
inline constexpr double kSliverFraction = 1e-3;

struct MeshReport {
  std::size_t n_cells = 0;
  std::size_t n_slivers = 0;
  double min_relative_volume = 0.0;  // smallest |V0| / mean V0
  std::int32_t n_parts = 0;
  double cells_per_part_mean = 0.0;
  double cells_per_part_std = 0.0;
  std::size_t fragments_moved = 0;     // disconnected pieces of METIS parts given to a neighbour
  std::size_t tiny_parts_merged = 0;   // parts with V0_P < kSliverFraction * mean cell V0
  std::size_t wall_cells_left_out = 0;     // cells with three corners on one wall's grains
  std::size_t wall_cells_joined = 0;       // those (and what they cut off) joined to their neighbours' parts
  std::size_t cut_off_cells_left_out = 0;  // cells cut off from the rest by leaving those out
  double triangulation_seconds = 0.0;  // Delaunay + canonical order + V0 (+ the wall cells' removal)
  double partition_seconds = 0.0;      // cell graph + METIS + repairs (a remesh: carry + inherited parts)
};

// Throws std::invalid_argument naming the first inconsistency: array sizes, grain indices outside
// [0, n_grains), a repeated vertex, part ids outside [0, n_parts), an empty part, a non-finite V0,
// or a part whose V0_P is not positive (u_P divides by it).
void validate(const PoreMesh& mesh, std::size_t n_grains);

// Assembles a mesh from stored arrays (a checkpoint) and validates it.
PoreMesh make_pore_mesh(std::vector<Cell> cells, std::vector<std::int32_t> part,
                        std::vector<double> reference_volume, std::int32_t n_parts,
                        std::size_t n_grains);

// Triangulates the centres (CGAL, exact predicates, sequential: reproducible) and partitions the
// cells into round(n_cells / cells_per_part) face-connected parts (METIS recursive bisection with
// METIS_OPTION_SEED = seed, then pieces of a disconnected part given to a neighbour).
// cells_per_part = 1: one cell per part, no METIS, slivers merged into a neighbour's part. Throws
// std::invalid_argument for fewer than 4 centres, a non-finite or duplicate centre, all centres
// coplanar, or cells_per_part < 1. `report` may be null.
// The bits of wall_grains: one per wall of a box (bit w for wall w).
inline constexpr int kWallBits = 6;

// wall_grains (empty, or one per centre): bit w set where the grain touches wall w. A cell with
// three or more corners on the grains of one wall is left out of the mesh before the partition:
// those cells are the flat ones between a wall's first layer of grains, whose stiffness sets the
// wet time step (docs/stability.md), and their water joins the boundary layer (V_L = V_box minus
// the cells kept); so does any piece of cells that this cuts off from the largest. Throws if no cell
// is left.
// With WallCells::joined the wall cells (and what they cut off) stay in the mesh but out of the
// partition: the other cells are partitioned, then each of them joins the part of the neighbour it
// shares most faces with, so that no part is made of flat wall cells alone (a draining mesh: the
// parts hold the wall cells' water, and flow_network takes its geometry from the kept cells).
enum class WallCells { left_out, joined };
PoreMesh build_pore_mesh(std::span<const Vec3> centres, double cells_per_part, int seed,
                         MeshReport* report, std::span<const std::uint8_t> wall_grains = {},
                         WallCells rule = WallCells::left_out);

// Per cell of `cells` (a mesh's, in its order), 1 where it is neither a wall cell of wall_grains
// nor cut off from the largest piece of the rest by them (all 1 with no wall grains): the cells
// build_pore_mesh keeps. Throws std::invalid_argument if no cell is left.
std::vector<char> kept_cells(std::span<const Cell> cells, std::span<const std::uint8_t> wall_grains);

// build_pore_mesh's first half: the Delaunay cells of the centres in canonical order, less the wall
// cells and what they cut off, with their signed volumes at the centres. Throws as build_pore_mesh.
struct TriangulatedCells {
  std::vector<Cell> cells;
  std::vector<double> volume;  // m^3, signed
  std::size_t wall_cells_left_out = 0, cut_off_cells_left_out = 0;
  double seconds = 0.0;
};
TriangulatedCells triangulate_cells(std::span<const Vec3> centres, std::span<const std::uint8_t> wall_grains = {});

struct Partition;
// The report of a mesh made of `cells` partitioned by `partition` (which took partition_seconds).
MeshReport describe_mesh(const PoreMesh& mesh, const TriangulatedCells& cells, const Partition& partition,
                         double partition_seconds);

// How many meshes build_pore_mesh has triangulated in this process (any thread). A dry scene must
// leave it unchanged: a stage the scene does not enable costs nothing (issue 6). Read by a test and
// by bench/feature_cost.cpp.
std::size_t pore_meshes_built();

}  // namespace quicksand::pore
