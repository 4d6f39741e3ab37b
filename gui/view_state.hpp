// What the viewer shows, as a small JSON file (`quicksand view RUN --state FILE` reopens it, and
// `--screenshot` renders it without a window): the snapshot, the field, its colour range, the
// cut, the region, the picked grain and the camera.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "gui/region.hpp"

namespace quicksand::gui {

class ViewStateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Camera {
  std::array<double, 3> position{}, focal_point{}, view_up{};
  double parallel_scale = 0.0;  // m, half the view's height (the frames are parallel projections)
};

struct ViewState {
  std::string stage;  // "" the run's own snapshots (a triaxial run's shear), or "compression"
  int snapshot = -1;  // index into the stage's run.pvd; -1 the newest
  std::string field = "pore_pressure";  // one of render::kFields
  std::string colourmap = "auto";       // one of render::kColourMaps
  std::optional<std::array<double, 2>> colour_range;  // fixed over time; unset: each frame's own
  int clip_axis = 1;                    // 0-2, or -1 for no cut
  double cut_at = 0.5;                  // the cut's place, a fraction of the box along its axis
  std::optional<double> chain_threshold;  // N, force chains drawn above it; unset: the mean |force|
  std::optional<Region> region;
  std::optional<long long> picked;  // a grain's id, highlighted and described in every snapshot
  std::optional<Camera> camera;  // unset: the frame of `quicksand render`
};

// The run directory of the state's stage: the run's own, or its compression/.
std::filesystem::path stage_directory(const std::filesystem::path& run_dir, const ViewState& state);

// Throws ViewStateError naming the file and the key, with what was expected.
ViewState read_view_state(const std::filesystem::path& file);
// Written under a temporary name and renamed; throws ViewStateError when it cannot be.
void write_view_state(const ViewState& state, const std::filesystem::path& file);

}  // namespace quicksand::gui
