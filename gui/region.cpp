#include "gui/region.hpp"

#include <vtkBox.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkQuicksandCoordination.h>
#include <vtkQuicksandPoreWater.h>
#include <vtkQuicksandStress.h>
#include <vtkSmartPointer.h>
#include <vtkSphere.h>

#include <algorithm>
#include <string>

namespace quicksand::gui {
namespace {

double field_value(vtkDataObject* data, const char* name, int component = 0) {
  vtkDataArray* a = data->GetFieldData()->GetArray(name);
  if (!a) throw render::RunReadError(std::string("the filters wrote no field array '") + name + "'");
  return a->GetComponent(0, component);
}

}  // namespace

Region Region::box(std::array<double, 3> lo, std::array<double, 3> hi) {
  Region r;
  r.lo = lo;
  r.hi = hi;
  return r;
}

Region Region::sphere(std::array<double, 3> centre, double radius) {
  Region r;
  r.shape = Shape::sphere;
  r.centre = centre;
  r.radius = radius;
  return r;
}

std::array<double, 6> Region::bounds() const {
  if (shape == Shape::box) return {lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]};
  return {centre[0] - radius, centre[0] + radius, centre[1] - radius,
          centre[1] + radius, centre[2] - radius, centre[2] + radius};
}

vtkSmartPointer<vtkImplicitFunction> Region::function() const {
  if (shape == Shape::sphere) {
    auto s = vtkSmartPointer<vtkSphere>::New();
    s->SetCenter(centre[0], centre[1], centre[2]);
    s->SetRadius(radius);
    return s;
  }
  auto b = vtkSmartPointer<vtkBox>::New();
  b->SetBounds(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]);
  return b;
}

Region central_region(const render::SnapshotData& snapshot, Region::Shape shape, double fraction) {
  double b[6];
  snapshot.grains->GetBounds(b);
  std::array<double, 3> centre{}, half{};
  for (int a = 0; a < 3; ++a) {
    centre[a] = 0.5 * (b[2 * a] + b[2 * a + 1]);
    half[a] = 0.5 * fraction * (b[2 * a + 1] - b[2 * a]);
  }
  if (shape == Region::Shape::sphere) return Region::sphere(centre, *std::min_element(half.begin(), half.end()));
  return Region::box({centre[0] - half[0], centre[1] - half[1], centre[2] - half[2]},
                     {centre[0] + half[0], centre[1] + half[1], centre[2] + half[2]});
}

namespace {

// `inside` null: the whole sample.
RegionMeasures measure(const render::SnapshotData& snapshot, vtkImplicitFunction* inside) {
  for (const char* name : {"contact_point", "branch", "normal_force", "tangential_force", "wall", "id_i", "id_j"})
    render::require_cell_array(snapshot.contacts, name, snapshot.contacts_file);
  render::require_point_array(snapshot.grains, "id", snapshot.grains_file);

  vtkNew<vtkQuicksandStress> stress;
  stress->SetInputData(snapshot.contacts);
  stress->SetImplicitFunction(inside);
  stress->Update();
  vtkNew<vtkQuicksandCoordination> coordination;
  coordination->SetInputData(snapshot.grains);
  coordination->SetContactsData(snapshot.contacts);
  coordination->SetImplicitFunction(inside);
  coordination->Update();

  RegionMeasures m;
  vtkDataObject* s = stress->GetOutputDataObject(0);
  for (int k = 0; k < 9; ++k) m.stress[k] = field_value(s, "effective_stress", k);
  m.p_eff = field_value(s, "p_eff");
  m.q_eff = field_value(s, "q_eff");
  m.contacts = field_value(s, "contacts_in_region");
  vtkDataObject* c = coordination->GetOutputDataObject(0);
  m.cn = field_value(c, "cn");
  m.cn_mech = field_value(c, "cn_mech");
  m.grains = field_value(c, "grains_in_region");
  if (snapshot.pores) {
    for (const char* name : {"pore_pressure", "volume", "reference_volume"})
      render::require_cell_array(snapshot.pores, name, snapshot.pores_file);
    vtkNew<vtkQuicksandPoreWater> pores;
    pores->SetInputData(snapshot.pores);
    pores->SetImplicitFunction(inside);
    pores->Update();
    vtkDataObject* w = pores->GetOutputDataObject(0);
    m.water = RegionMeasures::Water{field_value(w, "pore_pressure_mean"),
                                    field_value(w, "volumetric_strain"),
                                    field_value(w, "water_volume"),
                                    field_value(w, "cells_in_region")};
  }
  return m;
}

}  // namespace

RegionMeasures measure_region(const render::SnapshotData& snapshot, const Region& region) {
  return measure(snapshot, region.function());
}

RegionMeasures measure_sample(const render::SnapshotData& snapshot) { return measure(snapshot, nullptr); }

}  // namespace quicksand::gui
