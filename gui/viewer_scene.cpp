#include "gui/viewer_scene.hpp"

#include <vtkActor.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkSphereSource.h>
#include <vtkCamera.h>
#include <vtkNew.h>
#include <vtkOutlineSource.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <utility>

#include "gui/grain_pick.hpp"

namespace quicksand::gui {
namespace {

vtkSmartPointer<vtkActor> line_actor(vtkAlgorithm* source, double r, double g, double b) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(source->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(r, g, b);
  actor->GetProperty()->SetLineWidth(2.0);
  actor->GetProperty()->SetRepresentationToWireframe();
  actor->GetProperty()->LightingOff();
  return actor;
}

vtkSmartPointer<vtkActor> outline_actor(const Region& region) {
  if (region.shape == Region::Shape::sphere) {
    vtkNew<vtkSphereSource> sphere;
    sphere->SetCenter(region.centre.data());
    sphere->SetRadius(region.radius);
    sphere->SetThetaResolution(24);
    sphere->SetPhiResolution(12);
    return line_actor(sphere, 0.85, 0.1, 0.1);
  }
  vtkNew<vtkOutlineSource> outline;
  outline->SetBounds(region.bounds().data());
  return line_actor(outline, 0.85, 0.1, 0.1);
}

// A cyan cage a little larger than the picked grain, drawn in front of the grains around it.
vtkSmartPointer<vtkActor> highlight_actor(const render::SnapshotData& snap, long long id) {
  vtkDataArray* ids = snap.grains->GetPointData()->GetArray("id");
  vtkDataArray* radius = snap.grains->GetPointData()->GetArray("radius");
  if (!ids || !radius) return nullptr;
  for (vtkIdType k = 0; k < ids->GetNumberOfTuples(); ++k) {
    if (static_cast<long long>(ids->GetTuple1(k)) != id) continue;
    vtkNew<vtkSphereSource> cage;
    cage->SetCenter(snap.grains->GetPoint(k));
    cage->SetRadius(1.15 * radius->GetTuple1(k));
    cage->SetThetaResolution(16);
    cage->SetPhiResolution(8);
    return line_actor(cage, 0.0, 0.85, 0.95);
  }
  return nullptr;  // not in this snapshot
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

ViewerScene::~ViewerScene() = default;

render::SnapshotData ViewerScene::take_or_read(const std::filesystem::path& vtm) {
  if (auto read = prefetch_.take(vtm)) return std::move(*read);
  return render::read_snapshot(vtm);
}

void ViewerScene::prefetch(std::size_t index) {
  if (index < entries_.size() && !(snapshot_ && snapshot_->vtm == entries_[index].vtm))
    prefetch_.request(entries_[index].vtm);
}

void ViewerScene::show(const ViewState& state, vtkRenderWindow* window, int width, int height) {
  const std::size_t index = index_of(state);
  const FrameKey key{entries_.at(index).vtm, state.field, state.colourmap, state.clip_axis, state.cut_at,
                     state.colour_range,        state.chain_threshold, width,   height};
  if (!layers_ || !(key == key_)) {
    std::optional<render::SnapshotData> read;
    if (!snapshot_ || snapshot_->vtm != key.vtm) read = take_or_read(key.vtm);
    const render::SnapshotData& data = read ? *read : *snapshot_;
    render::FrameOptions options;
    options.field = state.field;
    options.colourmap = state.colourmap;
    options.clip_axis = state.clip_axis;
    options.cut_at = state.cut_at;
    options.range = state.colour_range;
    options.chain_threshold = state.chain_threshold;
    options.width = width;
    options.height = height;
    render::FrameLayers layers = render::compose_frame(data, options);  // throws before any change
    if (layers_) render::detach(*layers_, window);
    render::attach(layers, window);
    layers_ = layers;
    key_ = key;
    decorations_.clear();
    if (read) snapshot_ = std::move(read);
  }
  decorate(state);
  if (state.camera) {
    apply(*state.camera, layers_->sample->GetActiveCamera());
    layers_->sample->ResetCameraClippingRange();
  }
  prefetch(index + 1);
}

void ViewerScene::decorate(const ViewState& state) {
  for (const auto& actor : decorations_) layers_->sample->RemoveActor(actor);
  decorations_.clear();
  if (state.region) decorations_.push_back(outline_actor(*state.region));
  if (state.picked)
    if (auto cage = highlight_actor(*snapshot_, *state.picked)) decorations_.push_back(cage);
  for (const auto& actor : decorations_) layers_->sample->AddActor(actor);
}

vtkRenderer* ViewerScene::sample_renderer() const { return layers_ ? layers_->sample.Get() : nullptr; }

std::array<double, 2> ViewerScene::field_range() const {
  return layers_ ? layers_->field_range : std::array<double, 2>{};
}

std::optional<long long> ViewerScene::pick(double x, double y) const {
  if (!layers_) return std::nullopt;
  return pick_grain(layers_->sample, layers_->grains_shown, x, y);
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
