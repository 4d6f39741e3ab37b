#include "gui/region_widget.hpp"

#include <vtkBoxRepresentation.h>
#include <vtkBoxWidget2.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkPolyData.h>
#include <vtkProperty.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkSphereRepresentation.h>
#include <vtkSphereWidget2.h>

#include <utility>

namespace quicksand::gui {
namespace {

vtkBoxRepresentation* box_rep(vtkBoxWidget2* w) { return vtkBoxRepresentation::SafeDownCast(w->GetRepresentation()); }
vtkSphereRepresentation* sphere_rep(vtkSphereWidget2* w) {
  return vtkSphereRepresentation::SafeDownCast(w->GetRepresentation());
}

}  // namespace

RegionWidget::RegionWidget(vtkRenderWindowInteractor* interactor, std::function<void(const Region&)> moved)
    : moved_(std::move(moved)) {
  vtkNew<vtkBoxRepresentation> box;
  box->SetPlaceFactor(1.0);
  box->OutlineCursorWiresOff();
  box->GetOutlineProperty()->SetColor(0.85, 0.1, 0.1);
  box_->SetRepresentation(box);
  box_->RotationEnabledOff();  // the filters' vtkBox is axis-aligned
  vtkNew<vtkSphereRepresentation> sphere;
  sphere->SetRepresentationToWireframe();
  sphere->SetThetaResolution(24);
  sphere->SetPhiResolution(12);
  sphere->HandleVisibilityOn();
  sphere->HandleTextOff();
  sphere->RadialLineOff();
  sphere->GetSphereProperty()->SetColor(0.85, 0.1, 0.1);
  sphere->GetSphereProperty()->SetOpacity(0.35);
  sphere_->SetRepresentation(sphere);
  end_of_drag_->SetClientData(this);
  end_of_drag_->SetCallback(&RegionWidget::on_end_of_drag);
  for (vtkAbstractWidget* w : {static_cast<vtkAbstractWidget*>(box_), static_cast<vtkAbstractWidget*>(sphere_)}) {
    w->SetInteractor(interactor);
    w->AddObserver(vtkCommand::EndInteractionEvent, end_of_drag_);
  }
}

RegionWidget::~RegionWidget() {
  box_->Off();
  sphere_->Off();
}

void RegionWidget::place(const Region& region) {
  if (region.shape == Region::Shape::box) {
    double b[6];
    const auto bounds = region.bounds();
    std::copy(bounds.begin(), bounds.end(), b);
    box_rep(box_)->PlaceWidget(b);
  } else {
    sphere_rep(sphere_)->SetCenter(const_cast<double*>(region.centre.data()));
    sphere_rep(sphere_)->SetRadius(region.radius);
  }
}

void RegionWidget::show(const std::optional<Region>& region, vtkRenderer* renderer) {
  box_->Off();
  sphere_->Off();
  shown_.reset();
  if (!region || !renderer) return;
  vtkAbstractWidget* w = region->shape == Region::Shape::box ? static_cast<vtkAbstractWidget*>(box_)
                                                             : static_cast<vtkAbstractWidget*>(sphere_);
  w->SetDefaultRenderer(renderer);
  w->SetCurrentRenderer(renderer);
  w->GetRepresentation()->SetRenderer(renderer);
  place(*region);
  w->On();
  shown_ = region->shape;
}

std::optional<Region> RegionWidget::region() const {
  if (!shown_) return std::nullopt;
  if (*shown_ == Region::Shape::sphere) {
    double c[3];
    sphere_rep(sphere_)->GetCenter(c);
    return Region::sphere({c[0], c[1], c[2]}, sphere_rep(sphere_)->GetRadius());
  }
  vtkNew<vtkPolyData> hex;
  box_rep(box_)->GetPolyData(hex);
  double b[6];
  hex->GetBounds(b);
  return Region::box({b[0], b[2], b[4]}, {b[1], b[3], b[5]});
}

void RegionWidget::drag_to(const Region& region) {
  if (!shown_ || *shown_ != region.shape) return;
  place(region);
  (region.shape == Region::Shape::box ? static_cast<vtkAbstractWidget*>(box_) : static_cast<vtkAbstractWidget*>(sphere_))
      ->InvokeEvent(vtkCommand::EndInteractionEvent);
}

void RegionWidget::on_end_of_drag(vtkObject*, unsigned long, void* self, void*) {
  auto* widget = static_cast<RegionWidget*>(self);
  if (const auto region = widget->region()) widget->moved_(*region);
}

}  // namespace quicksand::gui
