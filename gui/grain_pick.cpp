#include "gui/grain_pick.hpp"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkUnstructuredGrid.h>

#include <cmath>
#include <limits>

namespace quicksand::gui {
namespace {

std::array<double, 3> world_at(vtkRenderer* renderer, double x, double y, double depth) {
  renderer->SetDisplayPoint(x, y, depth);
  renderer->DisplayToWorld();
  const double* w = renderer->GetWorldPoint();
  return {w[0] / w[3], w[1] / w[3], w[2] / w[3]};
}

std::array<double, 3> tuple3(vtkDataArray* a, vtkIdType k) {
  const double* t = a->GetTuple3(k);
  return {t[0], t[1], t[2]};
}

// The contact's forces on grain `id`: the arrays hold what i exerts on j.
GrainContact contact_of(vtkPolyData* contacts, vtkIdType k, long long id) {
  vtkCellData* cd = contacts->GetCellData();
  const long long i = static_cast<long long>(cd->GetArray("id_i")->GetTuple1(k));
  const long long j = static_cast<long long>(cd->GetArray("id_j")->GetTuple1(k));
  GrainContact c;
  c.wall = static_cast<int>(cd->GetArray("wall")->GetTuple1(k));
  c.other = c.wall >= 0 ? -1 : (i == id ? j : i);
  const double sign = (i == id) ? -1.0 : 1.0;  // for a wall contact i is the grain: the wall's reaction
  const auto fn = tuple3(cd->GetArray("normal_force"), k), ft = tuple3(cd->GetArray("tangential_force"), k);
  for (int a = 0; a < 3; ++a) {
    c.normal_force[a] = sign * fn[a];
    c.tangential_force[a] = sign * ft[a];
  }
  return c;
}

void add_pore_cells(const render::SnapshotData& snap, vtkIdType point, GrainReport& report) {
  if (!snap.pores) return;
  render::require_cell_array(snap.pores, "pore_pressure", snap.pores_file);
  render::require_cell_array(snap.pores, "volume", snap.pores_file);
  vtkNew<vtkIdList> cells;
  snap.pores->GetPointCells(point, cells);
  vtkDataArray* u = snap.pores->GetCellData()->GetArray("pore_pressure");
  vtkDataArray* v = snap.pores->GetCellData()->GetArray("volume");
  double uv = 0.0, volume = 0.0;
  for (vtkIdType c = 0; c < cells->GetNumberOfIds(); ++c) {
    uv += u->GetTuple1(cells->GetId(c)) * v->GetTuple1(cells->GetId(c));
    volume += v->GetTuple1(cells->GetId(c));
  }
  report.pore_cells = static_cast<int>(cells->GetNumberOfIds());
  report.pore_pressure = volume != 0.0 ? uv / volume : 0.0;
}

}  // namespace

std::optional<long long> pick_grain(vtkRenderer* renderer, vtkPolyData* grains, double x, double y) {
  if (!grains || grains->GetNumberOfPoints() == 0) return std::nullopt;
  const auto from = world_at(renderer, x, y, 0.0), to = world_at(renderer, x, y, 1.0);
  std::array<double, 3> d{to[0] - from[0], to[1] - from[1], to[2] - from[2]};
  const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (double& c : d) c /= length;
  vtkDataArray* radius = grains->GetPointData()->GetArray("radius");
  vtkDataArray* id = grains->GetPointData()->GetArray("id");
  if (!radius || !id) return std::nullopt;
  double nearest = std::numeric_limits<double>::infinity();
  vtkIdType hit = -1;
  for (vtkIdType k = 0; k < grains->GetNumberOfPoints(); ++k) {
    const double* p = grains->GetPoint(k);
    const double r = radius->GetTuple1(k);
    double along = 0.0, off2 = 0.0;
    for (int a = 0; a < 3; ++a) along += (p[a] - from[a]) * d[a];
    for (int a = 0; a < 3; ++a) off2 += std::pow(p[a] - from[a] - along * d[a], 2);
    if (off2 > r * r) continue;
    const double entry = along - std::sqrt(r * r - off2);
    if (entry < nearest) nearest = entry, hit = k;
  }
  if (hit < 0) return std::nullopt;
  return static_cast<long long>(id->GetTuple1(hit));
}

std::optional<GrainReport> describe_grain(const render::SnapshotData& snap, long long id) {
  for (const char* name : {"id", "radius", "velocity"}) render::require_point_array(snap.grains, name, snap.grains_file);
  for (const char* name : {"id_i", "id_j", "wall", "normal_force", "tangential_force"})
    render::require_cell_array(snap.contacts, name, snap.contacts_file);
  vtkDataArray* ids = snap.grains->GetPointData()->GetArray("id");
  vtkIdType point = -1;
  for (vtkIdType k = 0; k < ids->GetNumberOfTuples() && point < 0; ++k)
    if (static_cast<long long>(ids->GetTuple1(k)) == id) point = k;
  if (point < 0) return std::nullopt;

  GrainReport report;
  report.id = id;
  report.radius = snap.grains->GetPointData()->GetArray("radius")->GetTuple1(point);
  const double* p = snap.grains->GetPoint(point);
  report.position = {p[0], p[1], p[2]};
  report.velocity = tuple3(snap.grains->GetPointData()->GetArray("velocity"), point);
  vtkCellData* cd = snap.contacts->GetCellData();
  for (vtkIdType k = 0; k < snap.contacts->GetNumberOfCells(); ++k) {
    const long long i = static_cast<long long>(cd->GetArray("id_i")->GetTuple1(k));
    const long long j = static_cast<long long>(cd->GetArray("id_j")->GetTuple1(k));
    if (i == id || j == id) report.contacts.push_back(contact_of(snap.contacts, k, id));
  }
  add_pore_cells(snap, point, report);
  return report;
}

}  // namespace quicksand::gui
