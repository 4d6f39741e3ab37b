// The volume two tetrahedra share (docs/physics.md section 3, "Remeshing"): a remesh hands each new
// cell the water of the old cells it overlaps, so the water moves no farther than the geometry
// says.
#pragma once

#include <array>

#include "engine/core/vec3.hpp"

namespace quicksand::pore {

using Tet = std::array<Vec3, 4>;

// |a ∩ b| (m^3, >= 0) for two tetrahedra of either orientation: b clipped by a's four face planes
// (a convex polyhedron clipped plane by plane), its volume by the divergence theorem. A flat
// tetrahedron gives 0. Exact up to round-off: |a ∩ a| = |a| to about 1e-15 relative.
double overlap_volume(const Tet& a, const Tet& b);

}  // namespace quicksand::pore
