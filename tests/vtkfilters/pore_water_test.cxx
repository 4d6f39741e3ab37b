// vtkQuicksandPoreWater against hand sums on two tetrahedra: cell 0 at (0,0,0)-(1,0,0)-(0,1,0)-
// (0,0,1) mm, cell 1 the same shifted 2 mm along x, pressures 1000 and 3000 Pa; their "volume"
// arrays V and 2V (V = 1/6 mm^3: unequal, so that an unweighted mean or strain is wrong), their
// reference volumes 1.1 V and 1.8 V (cell 0 compressed, cell 1 stretched).
#include "filter_test_support.h"
#include "vtkBox.h"
#include "vtkCellData.h"
#include "vtkDataSet.h"
#include "vtkDoubleArray.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkQuicksandPoreWater.h"
#include "vtkSmartPointer.h"
#include "vtkSphere.h"
#include "vtkUnstructuredGrid.h"

namespace quicksand::test {
namespace {
constexpr double mm = 1e-3, V = mm * mm * mm / 6.0;  // a corner tetrahedron's volume

void AddCellArray(vtkUnstructuredGrid* grid, const char* name, double first, double second) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->InsertNextValue(first);
  a->InsertNextValue(second);
  grid->GetCellData()->AddArray(a);
}

vtkSmartPointer<vtkUnstructuredGrid> TwoCells(bool with_reference = true) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  vtkNew<vtkPoints> points;
  for (double shift : {0.0, 2.0 * mm}) {
    points->InsertNextPoint(shift, 0, 0);
    points->InsertNextPoint(shift + mm, 0, 0);
    points->InsertNextPoint(shift, mm, 0);
    points->InsertNextPoint(shift, 0, mm);
  }
  grid->SetPoints(points);
  for (vtkIdType first : {0, 4}) {
    const vtkIdType ids[4] = {first, first + 1, first + 2, first + 3};
    grid->InsertNextCell(VTK_TETRA, 4, ids);
  }
  AddCellArray(grid, "pore_pressure", 1000.0, 3000.0);
  AddCellArray(grid, "volume", V, 2.0 * V);
  if (with_reference) AddCellArray(grid, "reference_volume", 1.1 * V, 1.8 * V);
  return grid;
}
}  // namespace

TEST(PoreWaterFilter, WholeSampleIsTheVolumeWeightedMean) {
  vtkNew<vtkQuicksandPoreWater> water;
  water->SetInputData(TwoCells());
  water->Update();
  vtkDataObject* out = water->GetOutputDataObject(0);
  // (1000 V + 3000 2V) / 3V; 1 - 3V / 2.9V (the unweighted answers: 2000 Pa, 0.0017).
  EXPECT_NEAR(FieldValue(out, "pore_pressure_mean"), 7000.0 / 3.0, 2000.0 * tolerance);
  EXPECT_NEAR(FieldValue(out, "volumetric_strain"), 1.0 - 3.0 / 2.9, tolerance);
  EXPECT_NEAR(FieldValue(out, "water_volume"), 3.0 * V, 3.0 * V * tolerance);
  EXPECT_EQ(FieldValue(out, "cells_in_region"), 2.0);
}

TEST(PoreWaterFilter, ARegionTakesTheCellsWhoseCentroidIsInside) {
  vtkNew<vtkQuicksandPoreWater> water;
  water->SetInputData(TwoCells());
  // Holds cell 0's centroid (0.25 mm on each axis) and a corner of cell 1, not its centroid.
  vtkNew<vtkBox> box;
  box->SetBounds(0.1 * mm, 2.1 * mm, 0.1 * mm, 0.4 * mm, 0.1 * mm, 0.4 * mm);
  water->SetImplicitFunction(box);
  water->Update();
  vtkDataObject* out = water->GetOutputDataObject(0);
  EXPECT_NEAR(FieldValue(out, "pore_pressure_mean"), 1000.0, 1000.0 * tolerance);
  EXPECT_NEAR(FieldValue(out, "volumetric_strain"), 1.0 - 1.0 / 1.1, tolerance);
  EXPECT_EQ(FieldValue(out, "cells_in_region"), 1.0);
  vtkDataArray* in_region = vtkDataSet::SafeDownCast(out)->GetCellData()->GetArray("in_region");
  ASSERT_NE(in_region, nullptr);
  EXPECT_EQ(in_region->GetComponent(0, 0), 1.0);
  EXPECT_EQ(in_region->GetComponent(1, 0), 0.0);

  vtkNew<vtkSphere> sphere;  // about cell 1's centroid (2.25, 0.25, 0.25) mm
  sphere->SetCenter(2.25 * mm, 0.25 * mm, 0.25 * mm);
  sphere->SetRadius(0.1 * mm);
  water->SetImplicitFunction(sphere);
  water->Update();
  EXPECT_NEAR(FieldValue(water->GetOutputDataObject(0), "pore_pressure_mean"), 3000.0, 3000.0 * tolerance);
  EXPECT_NEAR(FieldValue(water->GetOutputDataObject(0), "volumetric_strain"), 1.0 - 2.0 / 1.8, tolerance);
  water->WholeSampleOn();
  water->Update();
  EXPECT_EQ(FieldValue(water->GetOutputDataObject(0), "cells_in_region"), 2.0);
}

TEST(PoreWaterFilter, AnEmptyRegionGivesZeros) {
  vtkNew<vtkQuicksandPoreWater> water;
  water->SetInputData(TwoCells());
  vtkNew<vtkSphere> far;
  far->SetCenter(1.0, 1.0, 1.0);
  far->SetRadius(1e-4);
  water->SetImplicitFunction(far);
  water->Update();
  EXPECT_EQ(FieldValue(water->GetOutputDataObject(0), "pore_pressure_mean"), 0.0);
  EXPECT_EQ(FieldValue(water->GetOutputDataObject(0), "cells_in_region"), 0.0);
}

TEST(PoreWaterFilter, AMissingArrayIsNamed) {
  vtkNew<vtkQuicksandPoreWater> water;
  water->SetInputData(TwoCells(/*with_reference=*/false));
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(water, log));
  EXPECT_NE(log->text.find("The pore cells' cell data has no array 'reference_volume'."), std::string::npos) << log->text;
}
}  // namespace quicksand::test
