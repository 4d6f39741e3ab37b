// One PNG frame of a snapshot: grains as spheres (vtkPointGaussianMapper with the radius array),
// the pore cells sliced so the inside shows, the strong contact force chains, the walls' edges, a
// colour bar with units, and the time and axial strain in a corner.
#pragma once

#include <vtkSmartPointer.h>

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "render/run_reader.hpp"

class vtkLookupTable;
class vtkPolyData;
class vtkRenderWindow;
class vtkRenderer;

namespace quicksand::render {

// Fields a frame can be coloured by: pore fields colour the pore slice (the grains stay grey),
// grain fields colour the grains (the slice is then coloured by partition); a vector by its
// magnitude.
inline constexpr const char* kFields[] = {"pore_pressure", "partition", "volumetric_strain", "coordination",
                                          "velocity", "force", "radius", "angular_velocity", "torque",
                                          "wall_contacts"};

// The fields' colour maps (`render --colormap`, the viewer's colouring): "auto" gives the signed
// fields (pore_pressure, volumetric_strain) the diverging cool-warm map and the magnitudes viridis;
// partitions keep their own colours whatever is asked.
inline constexpr const char* kColourMaps[] = {"auto", "viridis", "cool-warm"};

struct FrameOptions {
  std::string field = "pore_pressure";
  std::string colourmap = "auto";  // one of kColourMaps
  // The field's colour range, the same for every frame of a series; unset: the frame's own range
  // (from 0 for a grain field on viridis; about its centre on cool-warm: docs/commands.md).
  std::optional<std::array<double, 2>> range;
  int clip_axis = 1;  // 0-2: cut the sample across this axis and look along it; -1: no cut
  double cut_at = 0.5;  // where along that axis, as a fraction of the box (0.5: the middle)
  // The force chains drawn: contacts with |force| at least this (N); unset: the mean |force|.
  std::optional<double> chain_threshold;
  int width = 1024, height = 768;
};

// Whether a field is signed about a meaningful centre (pore pressure: suction or compression;
// volumetric strain: dilation or compaction), which "auto" colours cool-warm.
bool is_signed_field(std::string_view field);
// The field's colours for `colourmap` over a fixed range, or over the data's [lo, hi] with their
// mean: viridis over [lo, hi]; cool-warm (Moreland's diverging map) centred on 0 where the data
// straddle it, else on their mean, and as wide as the larger deviation either side, so its grey
// is the centre and equal deviations look equally deep. 256 entries.
vtkSmartPointer<vtkLookupTable> field_colours(const std::string& field, const std::string& colourmap,
                                              const std::optional<std::array<double, 2>>& fixed,
                                              double lo, double hi, double mean);

// A window for offscreen frames on an open X display (Display*, see x_display.hpp).
vtkSmartPointer<vtkRenderWindow> offscreen_window(void* display);

// A frame's two layers: the sample (its camera placed) in the left 80% of the window, and the
// white overlay below it that holds the colour bars and the caption. The viewer shows the same
// layers in its window. Throws RunReadError naming the file and the array when the snapshot
// lacks an array the frame needs.
struct FrameLayers {
  vtkSmartPointer<vtkRenderer> sample, overlay;
  vtkSmartPointer<vtkPolyData> grains_shown;  // the grains drawn (the cut leaves some out)
  std::array<double, 2> field_range{};          // the field's colour range (0, 0 for partition)
  double chain_threshold = 0.0;                 // N, the force chains' threshold used
};
FrameLayers compose_frame(const SnapshotData& snapshot, const FrameOptions& options);
// Adds the layers to a window (two layers, the overlay beneath) and takes them out again.
void attach(const FrameLayers& layers, vtkRenderWindow* window);
void detach(const FrameLayers& layers, vtkRenderWindow* window);

// The window's picture as a PNG (written under a temporary name and renamed); throws on failure.
void write_png(vtkRenderWindow* window, const std::filesystem::path& png);

// Renders the frame into `png` (written under a temporary name and renamed). Throws RunReadError
// naming the file and the array when the snapshot lacks an array the frame needs.
void render_frame(const SnapshotData& snapshot, const FrameOptions& options, vtkRenderWindow* window,
                  const std::filesystem::path& png);

}  // namespace quicksand::render
