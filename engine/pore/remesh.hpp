// Handing the water of one pore mesh to another triangulation of the same grain centres
// (docs/physics.md section 3, "Remeshing"): the grains have moved through their old cells' faces,
// a new Delaunay mesh is built, and each new cell takes the water of the old cells it overlaps.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "engine/core/vec3.hpp"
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

// Each old cell c of part P holds W_P and V0_P spread over the part's cells by their signed volume
// V_c at `positions`; a new cell d receives sum_c s_c |c ∩ d| W_P / V_P (s_c the sign of V_c, V_P
// = sum V_c), and for the rest of its volume, not covered by old cells (the old mesh left it to
// the layer, or outside its hull), the layer's W_L / V_L (free water, 1, without a layer); V0 the
// same way; scaled to d's volume where the old cells' net cover of d is not exactly once. A
// uniform field is carried exactly (every new part at the old u), any other is averaged over the
// new parts.
// Bitwise the same for any number of threads. std::invalid_argument when the sizes do not fit.
CarriedWater carry_water(const WaterState& old, const PoreMesh& fresh, std::span<const Vec3> positions);

}  // namespace quicksand::pore
