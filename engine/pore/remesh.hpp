// Handing the water of one pore mesh to another triangulation of the same grain centres
// (docs/physics.md section 3, "Remeshing"): the grains have moved through their old cells' faces,
// a new Delaunay mesh is built, and each new cell takes the water of the old cells it overlaps.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "engine/core/vec3.hpp"
#include "engine/pore/partition.hpp"
#include "engine/pore/pore_mesh.hpp"

namespace quicksand::pore {

// The boundary layer's water W_L, reference volume V0_L and volume V_L now (m^3).
struct LayerWater {
  double water = 0.0, reference = 0.0, volume = 0.0;
};

// The water of a mesh at the positions it is carried at: per part its stored water W_P (the
// undrained law's V0_P) and reference volume V0_P (m^3); with a boundary layer, the layer's.
// Without one, the space outside the mesh holds free water at u = 0 (W = V0 = V).
struct WaterState {
  const PoreMesh& mesh;
  std::span<const double> water, reference;
  std::optional<LayerWater> layer;
};

// What the new mesh receives: V0 per new cell, W per new part (its cells' sums, in cell order),
// and the layer's W_L and V0_L: what the old state held less what the new parts took, so that
// the total is conserved to round-off.
struct CarriedWater {
  std::vector<double> cell_reference;
  std::vector<double> part_water;
  std::optional<LayerWater> layer;  // volume unset (the constraint evaluates it)
};

// Per new cell: the water W and reference volume V0 it receives (as carry_water describes), and
// the old part it shares the most volume with (-1: no old cell covers it).
struct CellWater {
  std::vector<double> water, reference;
  std::vector<std::int32_t> old_part;
};
CellWater carry_to_cells(const WaterState& old, std::span<const Cell> cells,
                         std::span<const Vec3> positions);
// The new parts' sums of their cells' water, and the layer's remainder.
CarriedWater collect_water(const WaterState& old, CellWater cells,
                           std::span<const std::int32_t> part, std::int32_t n_parts);

// A remesh: the centres triangulated again (triangulate_cells, with the same wall-cell rule), the
// water carried to the new cells, and each new cell in the old part it shares the most volume with
// (inherit_partition), so a part stays the same pocket of water and keeps its pressure; only the
// cells around the grains that moved through faces change hands. The mesh's reference volumes are
// the carried V0. std::invalid_argument as build_pore_mesh.
struct Remeshed {
  PoreMesh mesh;
  CarriedWater water;
  MeshReport report;
};
Remeshed remesh(const WaterState& old, std::span<const Vec3> positions,
                std::span<const std::uint8_t> wall_grains = {});

// Each old cell c of part P holds W_P and V0_P spread over the part's cells by their signed volume
// V_c at `positions`; a new cell d receives sum_c s_c |c ∩ d| W_P / V_P (s_c the sign of V_c, V_P
// = sum V_c), and for the rest of its volume, not covered by old cells (the old mesh left it to
// the layer, or outside its hull), the layer's W_L / V_L (free water, 1, without a layer); V0 the
// same way; scaled to d's volume where the old cells' net cover of d is not exactly once. A
// uniform field is carried exactly (every new part at the old u), any other is averaged over the
// new parts.
// Bitwise the same for any number of threads. std::invalid_argument when the sizes do not fit.
CarriedWater carry_water(const WaterState& old, const PoreMesh& fresh,
                         std::span<const Vec3> positions);

}  // namespace quicksand::pore
