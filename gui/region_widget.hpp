// The region as a 3D widget in the view: a box (its faces dragged, kept axis-aligned) or a sphere
// (its centre and radius dragged). At the end of each drag it reports the region it now holds.
#pragma once

#include <vtkNew.h>
#include <vtkSmartPointer.h>

#include <functional>
#include <optional>

#include "gui/region.hpp"

class vtkBoxWidget2;
class vtkCallbackCommand;
class vtkRenderer;
class vtkRenderWindowInteractor;
class vtkSphereWidget2;

namespace quicksand::gui {

class RegionWidget {
 public:
  RegionWidget(vtkRenderWindowInteractor* interactor, std::function<void(const Region&)> moved);
  ~RegionWidget();
  RegionWidget(const RegionWidget&) = delete;
  RegionWidget& operator=(const RegionWidget&) = delete;

  // Shows `region` in `renderer` (the viewer's layers are new after each redraw); none, or a
  // null renderer, hides it. No report: only a drag reports.
  void show(const std::optional<Region>& region, vtkRenderer* renderer);
  void hide() { show(std::nullopt, nullptr); }
  // The region the widget holds now, none when hidden.
  std::optional<Region> region() const;
  // Ends a drag at `region`: the widget moves there and reports it, as a user's drag would.
  void drag_to(const Region& region);

 private:
  void place(const Region& region);
  static void on_end_of_drag(vtkObject*, unsigned long, void* self, void*);

  vtkNew<vtkBoxWidget2> box_;
  vtkNew<vtkSphereWidget2> sphere_;
  vtkNew<vtkCallbackCommand> end_of_drag_;
  std::function<void(const Region&)> moved_;
  std::optional<Region::Shape> shown_;
};

}  // namespace quicksand::gui
