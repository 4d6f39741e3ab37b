#include "export/datasets.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <numeric>
#include <string>

#include "engine/core/contact_records.hpp"
#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"

namespace quicksand::vtk_export {
namespace {

vtkSmartPointer<vtkDoubleArray> doubles(const char* name, int components, std::size_t n) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(static_cast<vtkIdType>(n));
  return a;
}

template <class Array>
vtkSmartPointer<Array> integers(const char* name, std::size_t n) {
  auto a = vtkSmartPointer<Array>::New();
  a->SetName(name);
  a->SetNumberOfTuples(static_cast<vtkIdType>(n));
  return a;
}

template <class... Arrays>
void add_arrays(vtkFieldData* to, const Arrays&... arrays) {
  (to->AddArray(arrays), ...);
}

void set(vtkDoubleArray* a, std::size_t k, const Vec3& v) {
  a->SetTypedTuple(static_cast<vtkIdType>(k), &v.x);  // Vec3 is three contiguous doubles
}

vtkSmartPointer<vtkPoints> points(std::size_t n) {
  auto p = vtkSmartPointer<vtkPoints>::New();
  p->SetDataTypeToDouble();
  p->SetNumberOfPoints(static_cast<vtkIdType>(n));
  return p;
}

bool holds(GrainRange piece, std::size_t i) { return i >= piece.begin && i < piece.end; }

void add_field_data(vtkDataObject* data, const Simulation& s) {
  vtkFieldData* f = data->GetFieldData();
  auto time = doubles("TimeValue", 1, 1);
  time->SetValue(0, s.time);
  auto step = integers<vtkTypeInt64Array>("step", 1);
  step->SetValue(0, s.step);
  auto size = doubles("box_size", 3, 1), reference_size = doubles("reference_box_size", 3, 1);
  for (int a = 0; a < 3; ++a) {
    size->SetValue(a, s.box.length(a));
    reference_size->SetValue(a, s.box.reference_length[a]);
  }
  add_arrays(f, time, step, size, reference_size);
}

}  // namespace

vtkSmartPointer<vtkPolyData> grains_dataset(const Simulation& s, GrainRange piece) {
  const Grains& g = s.grains;
  const std::size_t first = std::min(piece.begin, g.size()), n = std::min(piece.end, g.size()) - first;
  const ContactCounts counts = contact_counts(s);
  auto xyz = points(n);
  auto id = integers<vtkTypeInt64Array>("id", n);
  auto radius = doubles("radius", 1, n), velocity = doubles("velocity", 3, n),
       spin = doubles("angular_velocity", 3, n), force = doubles("force", 3, n),
       torque = doubles("torque", 3, n);
  auto coordination = integers<vtkIntArray>("coordination", n);
  auto wall_contacts = integers<vtkIntArray>("wall_contacts", n);
  vtkNew<vtkCellArray> vertices;
  vertices->AllocateExact(static_cast<vtkIdType>(n), static_cast<vtkIdType>(n));
  for (std::size_t p = 0; p < n; ++p) {
    const std::size_t i = first + p;
    const auto k = static_cast<vtkIdType>(p);
    xyz->SetPoint(k, g.position[i].x, g.position[i].y, g.position[i].z);
    id->SetValue(k, g.id[i]);
    radius->SetValue(k, g.radius[i]);
    set(velocity, p, g.velocity[i]);
    set(spin, p, g.angular_velocity[i]);
    set(force, p, g.force[i]);
    set(torque, p, g.torque[i]);
    coordination->SetValue(k, counts.grains[i]);
    wall_contacts->SetValue(k, counts.walls[i]);
    vertices->InsertNextCell(1, &k);
  }
  auto data = vtkSmartPointer<vtkPolyData>::New();
  data->SetPoints(xyz);
  data->SetVerts(vertices);  // so that every viewer shows the points without a glyph filter
  add_arrays(data->GetPointData(), id, radius, velocity, spin, force, torque, coordination, wall_contacts);
  add_field_data(data, s);
  return data;
}

vtkSmartPointer<vtkPolyData> contacts_dataset(const Simulation& s, GrainRange piece) {
  std::vector<ContactRecord> records = contact_records(s);
  std::erase_if(records, [&](const ContactRecord& r) { return !holds(piece, r.i); });
  const std::size_t n = records.size();
  auto xyz = points(2 * n);
  auto point = doubles("contact_point", 3, n), branch = doubles("branch", 3, n),
       normal = doubles("normal_force", 3, n), tangential = doubles("tangential_force", 3, n),
       force = doubles("force", 3, n), viscous = doubles("viscous_force", 3, n),
       overlap = doubles("overlap", 1, n);
  auto sliding = integers<vtkUnsignedCharArray>("sliding", n);
  auto wall = integers<vtkIntArray>("wall", n);
  auto id_i = integers<vtkTypeInt64Array>("id_i", n), id_j = integers<vtkTypeInt64Array>("id_j", n);
  vtkNew<vtkCellArray> lines;
  lines->AllocateExact(static_cast<vtkIdType>(n), static_cast<vtkIdType>(2 * n));
  for (std::size_t k = 0; k < n; ++k) {
    const ContactRecord& r = records[k];
    // A line from the first grain's centre along the branch: to the other centre, or to the
    // contact point on the wall.
    const Vec3 from = s.grains.position[r.i], to = from + r.branch;
    const vtkIdType ends[2] = {static_cast<vtkIdType>(2 * k), static_cast<vtkIdType>(2 * k + 1)};
    xyz->SetPoint(ends[0], from.x, from.y, from.z);
    xyz->SetPoint(ends[1], to.x, to.y, to.z);
    lines->InsertNextCell(2, ends);
    set(point, k, r.contact_point);
    set(branch, k, r.branch);
    set(normal, k, r.normal_force);
    set(tangential, k, r.tangential_force);
    set(force, k, r.normal_force + r.tangential_force);
    set(viscous, k, r.viscous_force);
    const auto c = static_cast<vtkIdType>(k);
    overlap->SetValue(c, r.overlap);
    sliding->SetValue(c, r.sliding ? 1 : 0);
    wall->SetValue(c, r.wall);
    id_i->SetValue(c, r.id_i);
    id_j->SetValue(c, r.id_j);
  }
  auto data = vtkSmartPointer<vtkPolyData>::New();
  data->SetPoints(xyz);
  data->SetLines(lines);
  add_arrays(data->GetCellData(), point, branch, normal, tangential, force, viscous, overlap, sliding, wall, id_i, id_j);
  add_field_data(data, s);
  return data;
}

vtkSmartPointer<vtkUnstructuredGrid> pores_dataset(const Simulation& s, GrainRange piece) {
  if (!find_pore_water(s)) return nullptr;
  std::vector<PoreCellRecord> cells = pore_records(s);
  const Grains& g = s.grains;
  const bool whole = piece.begin == 0 && piece.end >= g.size();
  std::erase_if(cells, [&](const PoreCellRecord& c) {
    return !holds(piece, static_cast<std::size_t>(*std::min_element(c.grains.begin(), c.grains.end())));
  });
  const std::size_t n = cells.size();
  // A piece's points: its cells' corners in grain order, renumbered.
  std::vector<std::int32_t> point_of(whole ? 0 : g.size(), -1), point_grains;
  if (whole) {
    point_grains.resize(g.size());
    std::iota(point_grains.begin(), point_grains.end(), 0);
  } else {
    for (const PoreCellRecord& c : cells)
      for (const std::int32_t i : c.grains) point_of[i] = 0;
    for (std::size_t i = 0; i < g.size(); ++i)
      if (point_of[i] == 0) {
        point_of[i] = static_cast<std::int32_t>(point_grains.size());
        point_grains.push_back(static_cast<std::int32_t>(i));
      }
    for (PoreCellRecord& c : cells)
      for (std::int32_t& i : c.grains) i = point_of[i];
  }
  auto xyz = points(point_grains.size());
  for (std::size_t k = 0; k < point_grains.size(); ++k) {
    const Vec3& x = g.position[point_grains[k]];
    xyz->SetPoint(static_cast<vtkIdType>(k), x.x, x.y, x.z);
  }
  auto partition = integers<vtkIntArray>("partition", n);
  auto pressure = doubles("pore_pressure", 1, n), strain = doubles("volumetric_strain", 1, n),
       volume = doubles("volume", 1, n), reference_volume = doubles("reference_volume", 1, n);
  auto inverted = integers<vtkUnsignedCharArray>("inverted", n);
  auto water_change = doubles("water_change", 1, n), inflow = doubles("water_inflow", 1, n);
  auto data = vtkSmartPointer<vtkUnstructuredGrid>::New();
  data->SetPoints(xyz);
  data->AllocateExact(static_cast<vtkIdType>(n), 4);
  for (std::size_t k = 0; k < n; ++k) {
    const PoreCellRecord& c = cells[k];
    const vtkIdType corners[4] = {c.grains[0], c.grains[1], c.grains[2], c.grains[3]};
    data->InsertNextCell(VTK_TETRA, 4, corners);
    const auto id = static_cast<vtkIdType>(k);
    partition->SetValue(id, c.partition);
    pressure->SetValue(id, c.pore_pressure);
    strain->SetValue(id, c.volumetric_strain);
    volume->SetValue(id, c.volume);
    reference_volume->SetValue(id, c.reference_volume);
    inverted->SetValue(id, c.inverted ? 1 : 0);
    water_change->SetValue(id, c.water_change);
    inflow->SetValue(id, c.inflow);
  }
  add_arrays(data->GetCellData(), partition, pressure, strain, volume, reference_volume, inverted,
             water_change, inflow);
  if (!whole) {
    auto id = integers<vtkTypeInt64Array>("id", point_grains.size());
    for (std::size_t k = 0; k < point_grains.size(); ++k) id->SetValue(static_cast<vtkIdType>(k), g.id[point_grains[k]]);
    data->GetPointData()->AddArray(id);
  }
  add_field_data(data, s);
  // The water between the mesh's hull and the walls is no cell: its pressure and volumes go with
  // the pores as field data (zeros without the layer), so u_b can be recomputed from the files.
  const pore::PoreConstraint& water = find_pore_water(s)->constraint();
  auto layer = doubles("boundary_layer", 3, 1);
  layer->SetValue(0, water.layer_pressure());
  layer->SetValue(1, water.layer_volume());
  layer->SetValue(2, water.layer_reference_volume());
  add_arrays(data->GetFieldData(), layer);
  return data;
}

vtkSmartPointer<vtkPolyData> walls_dataset(const Simulation& s) {
  const Box& box = s.box;
  auto xyz = points(4 * Box::kWalls);
  auto force = doubles("force", 3, Box::kWalls), stress = doubles("stress", 1, Box::kWalls);
  auto index = integers<vtkIntArray>("wall", Box::kWalls);
  vtkNew<vtkCellArray> quads;
  for (int w = 0; w < Box::kWalls; ++w) {
    const int a = Box::axis(w), u = (a + 1) % 3, v = (a + 2) % 3;
    // The wall's rectangle, its corners in order around it.
    const double cu[4] = {0, 1, 1, 0}, cv[4] = {0, 0, 1, 1};
    vtkIdType corners[4];
    for (int c = 0; c < 4; ++c) {
      Vec3 x;
      x[a] = box.walls[w].position;
      x[u] = box.walls[2 * u + static_cast<int>(cu[c])].position;
      x[v] = box.walls[2 * v + static_cast<int>(cv[c])].position;
      corners[c] = 4 * w + c;
      xyz->SetPoint(corners[c], x.x, x.y, x.z);
    }
    quads->InsertNextCell(4, corners);
    Vec3 f;
    f[a] = Box::outward(w) * box.walls[w].force;  // the grains push the wall outward
    set(force, static_cast<std::size_t>(w), f);
    stress->SetValue(w, box.stress(w));
    index->SetValue(w, w);
  }
  auto data = vtkSmartPointer<vtkPolyData>::New();
  data->SetPoints(xyz);
  data->SetPolys(quads);
  add_arrays(data->GetCellData(), force, stress, index);
  add_field_data(data, s);
  return data;
}

std::vector<SnapshotBlock> piece_blocks(const Simulation& s, GrainRange piece) {
  std::vector<SnapshotBlock> blocks{{"grains", grains_dataset(s, piece)}, {"contacts", contacts_dataset(s, piece)}};
  if (auto pores = pores_dataset(s, piece)) blocks.push_back({"pores", pores});
  return blocks;
}

std::vector<SnapshotBlock> snapshot_blocks(const Simulation& s) {
  std::vector<SnapshotBlock> blocks{{"grains", grains_dataset(s)}, {"contacts", contacts_dataset(s)}};
  if (auto pores = pores_dataset(s)) blocks.push_back({"pores", pores});
  blocks.push_back({"walls", walls_dataset(s)});
  return blocks;
}

}  // namespace quicksand::vtk_export
