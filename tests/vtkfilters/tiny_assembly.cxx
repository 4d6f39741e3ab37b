#include "tiny_assembly.h"

#include <array>
#include <cmath>
#include <initializer_list>

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"

namespace quicksand::test {
namespace {
using Vec = std::array<double, 3>;

vtkSmartPointer<vtkDoubleArray> Vectors(const char* name, std::initializer_list<Vec> values) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->SetNumberOfComponents(3);
  for (const Vec& v : values) {
    array->InsertNextTuple(v.data());
  }
  return array;
}

template <class Array, class Value>
vtkSmartPointer<Array> Scalars(const char* name, std::initializer_list<Value> values) {
  auto array = vtkSmartPointer<Array>::New();
  array->SetName(name);
  for (Value v : values) {
    array->InsertNextValue(v);
  }
  return array;
}

void AddSnapshotFields(vtkPolyData* data) {
  const double box[3] = {2.0, 2.5, 2.0};
  vtkNew<vtkDoubleArray> size;
  size->SetName("box_size");
  size->SetNumberOfComponents(3);
  size->InsertNextTuple(box);
  data->GetFieldData()->AddArray(size);
  vtkNew<vtkDoubleArray> time;
  time->SetName("TimeValue");
  time->InsertNextValue(0.25);
  data->GetFieldData()->AddArray(time);
}
}  // namespace

TinyAssembly MakeTinyAssembly() {
  TinyAssembly a;
  a.grains = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> centres;
  centres->SetDataTypeToDouble();
  for (const Vec& x : {Vec{0.45, 0.6, 0.6}, Vec{1.35, 0.6, 0.6}, Vec{0.45, 1.5, 0.6},
                       Vec{1.5, 1.5, 1.5}, Vec{1.5, 2.0, 0.4}}) {
    centres->InsertNextPoint(x.data());
  }
  a.grains->SetPoints(centres);
  vtkNew<vtkCellArray> vertices;
  for (vtkIdType g = 0; g < 5; ++g) {
    vertices->InsertNextCell(1, &g);
  }
  a.grains->SetVerts(vertices);
  vtkPointData* grain_data = a.grains->GetPointData();
  grain_data->AddArray(Scalars<vtkIdTypeArray, vtkIdType>("id", {10, 11, 12, 13, 14}));
  grain_data->AddArray(Scalars<vtkDoubleArray, double>("radius", {0.5, 0.5, 0.5, 0.3, 0.45}));
  grain_data->AddArray(Scalars<vtkIntArray, int>("coordination", {2, 1, 1, 0, 0}));
  grain_data->AddArray(Scalars<vtkIntArray, int>("wall_contacts", {1, 0, 1, 0, 1}));
  AddSnapshotFields(a.grains);

  // One line per contact from the grain centre to the contact point; the filters read only
  // the cell data.
  a.contacts = vtkSmartPointer<vtkPolyData>::New();
  const std::initializer_list<Vec> points = {
      {0.9, 0.6, 0.6}, {0.45, 1.05, 0.6}, {0.0, 0.6, 0.6}, {0.0, 1.5, 0.6}, {1.5, 2.0, 0.0}};
  const vtkIdType first_grain[5] = {0, 0, 0, 2, 4};
  vtkNew<vtkPoints> ends;
  ends->SetDataTypeToDouble();
  vtkNew<vtkCellArray> lines;
  vtkIdType c = 0;
  for (const Vec& x : points) {
    const vtkIdType line[2] = {ends->InsertNextPoint(centres->GetPoint(first_grain[c])),
                               ends->InsertNextPoint(x.data())};
    lines->InsertNextCell(2, line);
    ++c;
  }
  a.contacts->SetPoints(ends);
  a.contacts->SetLines(lines);
  vtkCellData* contact_data = a.contacts->GetCellData();
  contact_data->AddArray(Vectors("contact_point", points));
  contact_data->AddArray(Vectors(
      "branch",
      {{0.9, 0.0, 0.0}, {0.0, 0.9, 0.0}, {-0.45, 0.0, 0.0}, {-0.45, 0.0, 0.0}, {0.0, 0.0, -0.4}}));
  contact_data->AddArray(Vectors(
      "normal_force",
      {{2.0, 0.0, 0.0}, {0.0, 3.0, 0.0}, {-1.5, 0.0, 0.0}, {-0.5, 0.0, 0.0}, {0.0, 0.0, -0.8}}));
  contact_data->AddArray(Vectors(
      "tangential_force",
      {{0.0, 0.5, 0.0}, {0.0, 0.0, -1.0}, {0.0, 0.0, 0.0}, {0.0, 0.2, 0.0}, {0.0, 0.0, 0.0}}));
  // Large enough to change every result if a filter wrongly added it.
  contact_data->AddArray(Vectors(
      "viscous_force",
      {{0.7, 0.0, 0.0}, {0.0, -0.6, 0.0}, {0.3, 0.0, 0.0}, {0.1, 0.0, 0.0}, {0.0, 0.0, 0.2}}));
  contact_data->AddArray(Vectors(
      "force",
      {{2.0, 0.5, 0.0}, {0.0, 3.0, -1.0}, {-1.5, 0.0, 0.0}, {-0.5, 0.2, 0.0}, {0.0, 0.0, -0.8}}));
  contact_data->AddArray(Scalars<vtkDoubleArray, double>("overlap", {0.1, 0.1, 0.05, 0.05, 0.05}));
  contact_data->AddArray(Scalars<vtkIntArray, int>("sliding", {0, 1, 0, 0, 0}));
  contact_data->AddArray(Scalars<vtkIntArray, int>("wall", {-1, -1, 0, 0, 4}));
  contact_data->AddArray(Scalars<vtkIdTypeArray, vtkIdType>("id_i", {10, 10, 10, 12, 14}));
  contact_data->AddArray(Scalars<vtkIdTypeArray, vtkIdType>("id_j", {11, 12, -1, -1, -1}));
  AddSnapshotFields(a.contacts);
  return a;
}

HandStress StressFromSum(const double fb[9], double volume) {
  HandStress e{};
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      e.sigma[3 * a + b] = 0.5 * (fb[3 * a + b] + fb[3 * b + a]) / volume;
    }
  }
  e.p = (e.sigma[0] + e.sigma[4] + e.sigma[8]) / 3.0;
  double dev2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      const double d = e.sigma[3 * a + b] - (a == b ? e.p : 0.0);
      dev2 += d * d;
    }
  }
  e.q = std::sqrt(1.5 * dev2);
  return e;
}
}  // namespace quicksand::test
