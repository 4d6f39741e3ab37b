// The VTK datasets of one snapshot, built from the engine's state exactly as docs/run_directory.md
// lists them: grains (points), contacts (lines), pores (tetrahedra on the grain
// centres), walls (quads). Each carries the field data TimeValue (s), step, box_size and
// reference_box_size (m). Every physical array, points included, is Float64: Float32 positions
// at 3 cm err by ~2e-9 m against overlaps of ~1e-8 m.
#pragma once

#include <vtkSmartPointer.h>

#include <vector>

#include "engine/io/series.hpp"
#include "engine/core/simulation.hpp"

class vtkDataSet;
class vtkPolyData;
class vtkUnstructuredGrid;

namespace quicksand::vtk_export {

// `piece`: a run of the grains (a rank's piece of a distributed run's snapshot): those grains, the
// contacts whose first grain is one of them, the pore cells whose lowest corner is. A piece's pores
// hold as points only their cells' corners, each with the grain's `id` (render::read_snapshot
// joins the pieces on it); the whole sample's, every grain in order.
inline constexpr GrainRange kAllGrains{0, static_cast<std::size_t>(-1)};
vtkSmartPointer<vtkPolyData> grains_dataset(const Simulation& s, GrainRange piece = kAllGrains);
vtkSmartPointer<vtkPolyData> contacts_dataset(const Simulation& s, GrainRange piece = kAllGrains);
// Null for a dry run (no pore-water term).
vtkSmartPointer<vtkUnstructuredGrid> pores_dataset(const Simulation& s, GrainRange piece = kAllGrains);
vtkSmartPointer<vtkPolyData> walls_dataset(const Simulation& s);

// A snapshot's blocks in their order and with their names: grains, contacts, pores (not in a dry
// run), walls. The snapshot files and the Catalyst channel hold exactly these.
struct SnapshotBlock {
  const char* name;
  vtkSmartPointer<vtkDataSet> data;
};
std::vector<SnapshotBlock> snapshot_blocks(const Simulation& s);
// A piece's blocks: grains, contacts, pores (not in a dry run); the walls are whole, not pieces.
std::vector<SnapshotBlock> piece_blocks(const Simulation& s, GrainRange piece);

}  // namespace quicksand::vtk_export
