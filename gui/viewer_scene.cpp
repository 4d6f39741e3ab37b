#include "gui/viewer_scene.hpp"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkNew.h>
#include <vtkOutlineSource.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <utility>

namespace quicksand::gui {
namespace {

vtkSmartPointer<vtkActor> outline_actor(const RegionBox& box) {
  vtkNew<vtkOutlineSource> outline;
  outline->SetBounds(box.lo[0], box.hi[0], box.lo[1], box.hi[1], box.lo[2], box.hi[2]);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(outline->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(0.85, 0.1, 0.1);
  actor->GetProperty()->SetLineWidth(2.0);
  return actor;
}

void apply(const Camera& c, vtkCamera* camera) {
  camera->SetPosition(c.position.data());
  camera->SetFocalPoint(c.focal_point.data());
  camera->SetViewUp(c.view_up.data());
  camera->SetParallelScale(c.parallel_scale);
}

}  // namespace

ViewerScene::ViewerScene(std::filesystem::path run_dir) : run_dir_(std::move(run_dir)) {
  entries_ = render::read_run_collection(run_dir_);
  if (entries_.empty())
    throw render::RunReadError((run_dir_ / "run.pvd").string() + ": lists no snapshot yet");
}

bool ViewerScene::refresh() {
  std::vector<render::SnapshotEntry> now = render::read_run_collection(run_dir_);
  const bool grew = now.size() > entries_.size();
  if (grew) entries_ = std::move(now);
  return grew;
}

std::size_t ViewerScene::index_of(const ViewState& state) const {
  if (state.snapshot < 0) return entries_.size() - 1;
  return std::min(static_cast<std::size_t>(state.snapshot), entries_.size() - 1);
}

void ViewerScene::show(const ViewState& state, vtkRenderWindow* window, int width, int height) {
  const render::SnapshotEntry& wanted = entries_.at(index_of(state));
  std::optional<render::SnapshotData> read;
  if (!snapshot_ || snapshot_->vtm != wanted.vtm) read = render::read_snapshot(wanted.vtm);
  const render::SnapshotData& data = read ? *read : *snapshot_;
  render::FrameOptions options;
  options.field = state.field;
  options.clip_axis = state.clip_axis;
  options.width = width;
  options.height = height;
  render::FrameLayers layers = render::compose_frame(data, options);  // throws before any change
  if (state.region) layers.sample->AddActor(outline_actor(*state.region));
  if (state.camera) {
    apply(*state.camera, layers.sample->GetActiveCamera());
    layers.sample->ResetCameraClippingRange();
  }
  if (layers_) render::detach(*layers_, window);
  render::attach(layers, window);
  layers_ = layers;
  if (read) snapshot_ = std::move(read);
}

std::optional<Camera> ViewerScene::camera() const {
  if (!layers_) return std::nullopt;
  vtkCamera* c = layers_->sample->GetActiveCamera();
  Camera out;
  c->GetPosition(out.position.data());
  c->GetFocalPoint(out.focal_point.data());
  c->GetViewUp(out.view_up.data());
  out.parallel_scale = c->GetParallelScale();
  return out;
}

}  // namespace quicksand::gui
