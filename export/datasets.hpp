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

vtkSmartPointer<vtkPolyData> grains_dataset(const Simulation& s);
vtkSmartPointer<vtkPolyData> contacts_dataset(const Simulation& s);
// Null for a dry run (no pore-water term).
vtkSmartPointer<vtkUnstructuredGrid> pores_dataset(const Simulation& s);
vtkSmartPointer<vtkPolyData> walls_dataset(const Simulation& s);

// A snapshot's blocks in their order and with their names: grains, contacts, pores (not in a dry
// run), walls. The snapshot files and the Catalyst channel hold exactly these.
struct SnapshotBlock {
  const char* name;
  vtkSmartPointer<vtkDataSet> data;
};
std::vector<SnapshotBlock> snapshot_blocks(const Simulation& s);

}  // namespace quicksand::vtk_export
