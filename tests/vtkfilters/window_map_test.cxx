// vtkQuicksandWindowMap on the tiny assembly: three overlapping windows along x, each measured as
// the box filters measure the same box.
#include "filter_test_support.h"
#include "tiny_assembly.h"
#include "vtkBox.h"
#include "vtkCellData.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkQuicksandCoordination.h"
#include "vtkQuicksandStress.h"
#include "vtkQuicksandWindowMap.h"

namespace quicksand::test {
namespace {
double CellValue(vtkImageData* image, const char* name, vtkIdType window, int component = 0) {
  vtkDataArray* array = image->GetCellData()->GetArray(name);
  EXPECT_NE(array, nullptr) << name;
  return array ? array->GetComponent(window, component) : 0.0;
}

// The box filters on one window's box, to compare with the map's cell (a guard: they share the
// contact sums; this checks the windows' layout, the hand values below check the sums).
void ExpectSameAsBoxFilters(const TinyAssembly& a, vtkImageData* map, vtkIdType window,
                            const double bounds[6]) {
  vtkNew<vtkBox> box;
  box->SetBounds(bounds);
  vtkNew<vtkQuicksandStress> stress;
  stress->SetInputData(a.contacts);
  stress->SetImplicitFunction(box);
  stress->Update();
  vtkNew<vtkQuicksandCoordination> coordination;
  coordination->SetInputData(a.grains);
  coordination->SetContactsData(a.contacts);
  coordination->SetImplicitFunction(box);
  coordination->Update();
  for (int k = 0; k < 9; ++k) {
    EXPECT_NEAR(CellValue(map, "effective_stress", window, k),
                FieldValue(stress->GetOutputDataObject(0), "effective_stress", k), tolerance);
  }
  EXPECT_NEAR(CellValue(map, "p_eff", window), FieldValue(stress->GetOutputDataObject(0), "p_eff"),
              tolerance);
  EXPECT_NEAR(CellValue(map, "q_eff", window), FieldValue(stress->GetOutputDataObject(0), "q_eff"),
              tolerance);
  EXPECT_EQ(CellValue(map, "contacts", window),
            FieldValue(stress->GetOutputDataObject(0), "contacts_in_region"));
  EXPECT_NEAR(CellValue(map, "cn", window), FieldValue(coordination->GetOutputDataObject(0), "cn"),
              tolerance);
  EXPECT_NEAR(CellValue(map, "cn_mech", window),
              FieldValue(coordination->GetOutputDataObject(0), "cn_mech"), tolerance);
  EXPECT_EQ(CellValue(map, "grains", window),
            FieldValue(coordination->GetOutputDataObject(0), "grains_in_region"));
}
}  // namespace

TEST(WindowMap, OverlappingWindowsAlongX) {
  // 3 windows over x in [0, 2] sharing a quarter: 2 / (3 - 2 x 0.25) = 0.8 long, 0.6 apart:
  // [0, 0.8], [0.6, 1.4], [1.2, 2]; y and z whole (one window each), V = 0.8 x 2.5 x 2 = 4.
  const TinyAssembly a = MakeTinyAssembly();
  vtkNew<vtkQuicksandWindowMap> map;
  map->SetInputData(a.grains);
  map->SetContactsData(a.contacts);
  map->SetWindowCount(3, 1, 1);
  map->SetOverlap(0.25);
  map->SetBounds(0.0, 2.0, 0.0, 2.5, 0.0, 2.0);
  map->Update();
  vtkImageData* image = map->GetOutput();

  int dimensions[3];
  image->GetDimensions(dimensions);
  EXPECT_EQ(dimensions[0], 4);
  EXPECT_EQ(dimensions[1], 2);
  EXPECT_EQ(dimensions[2], 2);
  double origin[3], spacing[3];
  image->GetOrigin(origin);
  image->GetSpacing(spacing);
  EXPECT_NEAR(origin[0], 0.1, tolerance);  // cells centred on the windows: 0.4, 1.0, 1.6
  EXPECT_NEAR(spacing[0], 0.6, tolerance);
  EXPECT_NEAR(spacing[1], 2.5, tolerance);
  EXPECT_NEAR(FieldValue(image, "window_size", 0), 0.8, tolerance);

  // Window 0 holds c1 (x = 0.45) and grains 0 and 2: cn (2 + 1) / 2, both non-rattlers joined
  // by c1. sigma_yy = 2.7 / 4, sigma_yz = -0.9 / 2 / 4.
  EXPECT_EQ(CellValue(image, "contacts", 0), 1);
  EXPECT_EQ(CellValue(image, "grains", 0), 2);
  EXPECT_NEAR(CellValue(image, "cn", 0), 1.5, tolerance);
  EXPECT_NEAR(CellValue(image, "cn_mech", 0), 1.0, tolerance);
  EXPECT_NEAR(CellValue(image, "effective_stress", 0, 4), 2.7 / 4.0, tolerance);
  EXPECT_NEAR(CellValue(image, "effective_stress", 0, 5), -0.45 / 4.0, tolerance);
  EXPECT_NEAR(CellValue(image, "p_eff", 0), 2.7 / 12.0, tolerance);
  // Window 1 holds c0 (x = 0.9) and grain 1, a rattler: cn 1, cn_mech 0.
  EXPECT_EQ(CellValue(image, "contacts", 1), 1);
  EXPECT_NEAR(CellValue(image, "cn", 1), 1.0, tolerance);
  EXPECT_NEAR(CellValue(image, "cn_mech", 1), 0.0, tolerance);
  EXPECT_NEAR(CellValue(image, "effective_stress", 1, 0), 1.8 / 4.0, tolerance);
  // Window 2 holds no contact and grains 1, 3, 4 (1 + 0 + 0 contacts).
  EXPECT_EQ(CellValue(image, "contacts", 2), 0);
  EXPECT_NEAR(CellValue(image, "cn", 2), 1.0 / 3.0, tolerance);
  EXPECT_NEAR(CellValue(image, "p_eff", 2), 0.0, tolerance);

  const double windows[3][6] = {{0.0, 0.8, 0.0, 2.5, 0.0, 2.0},
                                {0.6, 1.4, 0.0, 2.5, 0.0, 2.0},
                                {1.2, 2.0, 0.0, 2.5, 0.0, 2.0}};
  for (vtkIdType w = 0; w < 3; ++w) {
    ExpectSameAsBoxFilters(a, image, w, windows[w]);
  }
}

TEST(WindowMap, GivenSizeSpreadsTheWindowsOverTheBounds) {
  // Windows 0.8 long, three of them from 0 to 2: 0.6 apart, the same windows as an overlap of
  // 0.25 gives (above); y keeps its overlap-derived size, the whole 2.5.
  const TinyAssembly a = MakeTinyAssembly();
  vtkNew<vtkQuicksandWindowMap> map;
  map->SetInputData(a.grains);
  map->SetContactsData(a.contacts);
  map->SetWindowCount(3, 1, 1);
  map->SetWindowSize(0.8, 0.0, 2.0);
  map->SetBounds(0.0, 2.0, 0.0, 2.5, 0.0, 2.0);
  map->Update();
  vtkImageData* image = map->GetOutput();
  EXPECT_NEAR(FieldValue(image, "window_size", 1), 2.5, tolerance);
  EXPECT_NEAR(FieldValue(image, "window_overlap", 0), 0.25, tolerance);
  const double windows[3][6] = {{0.0, 0.8, 0.0, 2.5, 0.0, 2.0},
                                {0.6, 1.4, 0.0, 2.5, 0.0, 2.0},
                                {1.2, 2.0, 0.0, 2.5, 0.0, 2.0}};
  for (vtkIdType w = 0; w < 3; ++w) {
    ExpectSameAsBoxFilters(a, image, w, windows[w]);
  }

  map->SetWindowSize(0.8, 0.0, 2.5);  // longer than the region along z
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(map, log));
  EXPECT_NE(log->text.find("WindowSize 2.5 along axis 2"), std::string::npos) << log->text;
}

TEST(WindowMap, DefaultBoundsAreTheGrainCentres) {
  const TinyAssembly a = MakeTinyAssembly();
  vtkNew<vtkQuicksandWindowMap> map;
  map->SetInputData(a.grains);
  map->SetContactsData(a.contacts);
  map->SetWindowCount(1, 1, 1);
  map->Update();
  double bounds[6];
  a.grains->GetBounds(bounds);
  ExpectSameAsBoxFilters(a, map->GetOutput(), 0, bounds);
  EXPECT_EQ(CellValue(map->GetOutput(), "contacts", 0), 2);
}

TEST(WindowMap, MissingArrayIsAnErrorNamingIt) {
  const TinyAssembly a = MakeTinyAssembly();
  a.contacts->GetCellData()->RemoveArray("tangential_force");
  vtkNew<vtkQuicksandWindowMap> map;
  map->SetInputData(a.grains);
  map->SetContactsData(a.contacts);
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(map, log));
  EXPECT_NE(log->text.find("no array 'tangential_force'"), std::string::npos) << log->text;
}
}  // namespace quicksand::test
