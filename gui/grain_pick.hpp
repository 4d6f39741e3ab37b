// Picking a grain in the 3D view and what the viewer's grain panel says of it: the ray through a
// pixel meets the drawn spheres (the cut leaves some out) and the nearest hit is picked; its
// contacts and the pore cells around it come from the same snapshot's arrays.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "render/run_reader.hpp"

class vtkPolyData;
class vtkRenderer;

namespace quicksand::gui {

// The id (the `id` array) of the grain drawn at display pixel (x, y) of `renderer` (VTK's
// display coordinates: origin at the bottom left), or none when the pixel shows no grain.
std::optional<long long> pick_grain(vtkRenderer* renderer, vtkPolyData* grains_shown, double x, double y);

struct GrainContact {
  long long other = -1;  // the other grain's id, -1 for a wall
  int wall = -1;         // 0-5 for a wall contact
  std::array<double, 3> normal_force{}, tangential_force{};  // N, on this grain
};

struct GrainReport {
  long long id = 0;
  double radius = 0.0;                   // m
  std::array<double, 3> position{}, velocity{};
  std::vector<GrainContact> contacts;
  int pore_cells = 0;            // tetrahedra with the grain as a vertex (0 in a dry run)
  double pore_pressure = 0.0;    // Pa, their volume-weighted mean
};

// None when the snapshot holds no grain of that id; throws RunReadError naming the file when an
// array the report reads is missing.
std::optional<GrainReport> describe_grain(const render::SnapshotData& snapshot, long long id);

}  // namespace quicksand::gui
