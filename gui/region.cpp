#include "gui/region.hpp"

#include <vtkBox.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkQuicksandCoordination.h>
#include <vtkQuicksandStress.h>

#include <string>

namespace quicksand::gui {
namespace {

double field_value(vtkDataObject* data, const char* name, int component = 0) {
  vtkDataArray* a = data->GetFieldData()->GetArray(name);
  if (!a) throw render::RunReadError(std::string("the filters wrote no field array '") + name + "'");
  return a->GetComponent(0, component);
}

}  // namespace

RegionBox central_box(const render::SnapshotData& snapshot, double fraction) {
  double b[6];
  snapshot.grains->GetBounds(b);
  RegionBox box;
  for (int a = 0; a < 3; ++a) {
    const double centre = 0.5 * (b[2 * a] + b[2 * a + 1]), half = 0.5 * fraction * (b[2 * a + 1] - b[2 * a]);
    box.lo[a] = centre - half;
    box.hi[a] = centre + half;
  }
  return box;
}

RegionMeasures measure_region(const render::SnapshotData& snapshot, const RegionBox& box) {
  for (const char* name : {"contact_point", "branch", "normal_force", "tangential_force", "wall", "id_i", "id_j"})
    render::require_cell_array(snapshot.contacts, name, snapshot.contacts_file);
  render::require_point_array(snapshot.grains, "id", snapshot.grains_file);
  vtkNew<vtkBox> region;
  region->SetBounds(box.lo[0], box.hi[0], box.lo[1], box.hi[1], box.lo[2], box.hi[2]);

  vtkNew<vtkQuicksandStress> stress;
  stress->SetInputData(snapshot.contacts);
  stress->SetImplicitFunction(region);
  stress->Update();
  vtkNew<vtkQuicksandCoordination> coordination;
  coordination->SetInputData(snapshot.grains);
  coordination->SetContactsData(snapshot.contacts);
  coordination->SetImplicitFunction(region);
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
  return m;
}

}  // namespace quicksand::gui
