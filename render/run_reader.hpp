// Reads what `quicksand run` wrote for VTK (docs/run_directory.md): run.pvd and the snapshots it
// lists. Knows the file formats only, not the engine. Bad input throws RunReadError naming the
// file and what was expected there.
#pragma once

#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>


namespace quicksand::render {

class RunReadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SnapshotEntry {
  double time;                     // s
  std::filesystem::path vtm;       // absolute
};

// The snapshots of run.pvd, in its order.
std::vector<SnapshotEntry> read_run_collection(const std::filesystem::path& run_dir);

struct SnapshotData {
  std::filesystem::path vtm;
  vtkSmartPointer<vtkPolyData> grains, contacts, walls;
  vtkSmartPointer<vtkUnstructuredGrid> pores;  // null for a dry run
  std::filesystem::path grains_file, contacts_file, walls_file, pores_file;  // for messages
  double time = 0.0;    // s, the field data TimeValue
  long long step = 0;
  double axial_strain = 0.0;  // 1 - lz / lz0 from box_size and reference_box_size
};

SnapshotData read_snapshot(const std::filesystem::path& vtm);

// Throws RunReadError naming `file` unless `data` has the point (or cell) array `name`.
void require_point_array(vtkPolyData* data, const char* name, const std::filesystem::path& file);
void require_cell_array(vtkDataSet* data, const char* name, const std::filesystem::path& file);

}  // namespace quicksand::render
