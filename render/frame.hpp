// One PNG frame of a snapshot: grains as spheres (vtkPointGaussianMapper with the radius array),
// the pore cells sliced so the inside shows, the strong contact force chains, a colour bar with
// units, and the time and axial strain in a corner.
#pragma once

#include <vtkSmartPointer.h>

#include <filesystem>
#include <string>

#include "render/run_reader.hpp"

class vtkRenderWindow;

namespace quicksand::render {

// Fields a frame can be coloured by: pore fields colour the pore slice (the grains stay grey),
// grain fields colour the grains (the slice is then coloured by partition).
inline constexpr const char* kFields[] = {"pore_pressure", "partition", "coordination", "velocity",
                                          "force"};

struct FrameOptions {
  std::string field = "pore_pressure";
  int clip_axis = 1;  // 0-2: cut the sample at the middle of this axis and look along it; -1: no cut
  int width = 1024, height = 768;
};

// A window for offscreen frames on an open X display (Display*, see x_display.hpp).
vtkSmartPointer<vtkRenderWindow> offscreen_window(void* display);

// Renders the frame into `png` (written under a temporary name and renamed). Throws RunReadError
// naming the file and the array when the snapshot lacks an array the frame needs.
void render_frame(const SnapshotData& snapshot, const FrameOptions& options, vtkRenderWindow* window,
                  const std::filesystem::path& png);

}  // namespace quicksand::render
