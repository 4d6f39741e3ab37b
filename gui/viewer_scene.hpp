// The run directory the viewer shows and the VTK scene of one of its snapshots: the frame of
// `quicksand render` (render::compose_frame) with the region's outline, the picked grain's
// highlight and the state's camera, in any render window: the Qt window's and the headless
// screenshot's are drawn by this one code.
#pragma once

#include <vtkSmartPointer.h>

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <optional>
#include <vector>

#include "gui/snapshot_prefetch.hpp"
#include "gui/view_state.hpp"
#include "render/frame.hpp"
#include "render/run_reader.hpp"

class vtkActor;
class vtkRenderWindow;
class vtkRenderer;

namespace quicksand::gui {

class ViewerScene {
 public:
  // Throws RunReadError naming run.pvd when the folder holds no run with a snapshot.
  explicit ViewerScene(std::filesystem::path run_dir);
  ~ViewerScene();
  // Reads run.pvd again; true when it lists more snapshots than before (a run still writing).
  bool refresh();
  std::size_t size() const { return entries_.size(); }
  const render::SnapshotEntry& entry(std::size_t i) const { return entries_.at(i); }
  // The snapshot index a state shows: its own, or the newest for -1 (clamped to the run's).
  std::size_t index_of(const ViewState& state) const;

  // Shows the state in the window (reading its snapshot when it is not the one shown); throws
  // RunReadError naming the file and the array when the snapshot cannot be shown, leaving the
  // window as it was. The frame is composed again only when its snapshot, field, colour range,
  // cut, chains or size changed: a new region or pick only redraws their outlines. The next snapshot is
  // read in the background meanwhile, so that playing forward does not wait for the disk.
  void show(const ViewState& state, vtkRenderWindow* window, int width, int height);
  // The snapshot last shown (valid after a show).
  bool has_snapshot() const { return snapshot_.has_value(); }
  const render::SnapshotData& snapshot() const { return *snapshot_; }
  // The sample layer's camera as it is now (the user may have turned it); unset before a show.
  std::optional<Camera> camera() const;
  // The layer the sample is drawn in (null before a show), for the region's 3D widget.
  vtkRenderer* sample_renderer() const;
  // The field's colour range and the force chains' threshold (N) in the frame shown.
  std::array<double, 2> field_range() const;
  double chain_threshold() const { return layers_ ? layers_->chain_threshold : 0.0; }
  // The grains drawn (null before a show).
  vtkPolyData* grains_shown() const { return layers_ ? layers_->grains_shown.Get() : nullptr; }
  // The grain drawn at display pixel (x, y) of the window (VTK's coordinates), if any.
  std::optional<long long> pick(double x, double y) const;

 private:
  // What the composed frame depends on.
  struct FrameKey {
    std::filesystem::path vtm;
    std::string field, colourmap;
    int clip_axis = 0;
    double cut_at = 0.5;
    std::optional<std::array<double, 2>> range;
    std::optional<double> chain_threshold;
    int width = 0, height = 0;
    bool operator==(const FrameKey&) const = default;
  };
  render::SnapshotData take_or_read(const std::filesystem::path& vtm);
  void prefetch(std::size_t index);
  void decorate(const ViewState& state);

  std::filesystem::path run_dir_;
  std::vector<render::SnapshotEntry> entries_;
  std::optional<render::SnapshotData> snapshot_;
  std::optional<render::FrameLayers> layers_;
  FrameKey key_;
  std::vector<vtkSmartPointer<vtkActor>> decorations_;  // the region's outline, the picked grain's cage
  SnapshotPrefetch prefetch_;
};

}  // namespace quicksand::gui
