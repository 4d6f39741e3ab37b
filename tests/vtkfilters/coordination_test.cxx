// vtkQuicksandCoordination against the tiny assembly's hand counts (tiny_assembly.h): grain-grain
// contacts per grain 2 1 1 0 0, wall contacts 1 0 1 0 1, so grains 1, 3 and 4 are rattlers.
#include <vector>

#include "filter_test_support.h"
#include "tiny_assembly.h"
#include "vtkBox.h"
#include "vtkCellData.h"
#include "vtkDataSet.h"
#include "vtkIdTypeArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkQuicksandCoordination.h"
#include "vtkSphere.h"

namespace quicksand::test {
namespace {
vtkNew<vtkQuicksandCoordination> CoordinationOf(const TinyAssembly& a) {
  vtkNew<vtkQuicksandCoordination> coordination;
  coordination->SetInputData(a.grains);
  coordination->SetContactsData(a.contacts);
  return coordination;
}

std::vector<double> PointValues(vtkDataObject* out, const char* name) {
  vtkDataArray* array = vtkDataSet::SafeDownCast(out)->GetPointData()->GetArray(name);
  EXPECT_NE(array, nullptr) << name;
  std::vector<double> values;
  for (vtkIdType g = 0; array && g < array->GetNumberOfTuples(); ++g) {
    values.push_back(array->GetComponent(g, 0));
  }
  return values;
}
}  // namespace

TEST(Coordination, WholeSampleAsTheEngineDefinesIt) {
  const TinyAssembly a = MakeTinyAssembly();
  auto coordination = CoordinationOf(a);
  coordination->Update();
  vtkDataObject* out = coordination->GetOutputDataObject(0);
  EXPECT_EQ(PointValues(out, "contact_count"), (std::vector<double>{2, 1, 1, 0, 0}));
  EXPECT_EQ(PointValues(out, "wall_contact_count"), (std::vector<double>{1, 0, 1, 0, 1}));
  EXPECT_EQ(PointValues(out, "rattler"), (std::vector<double>{0, 1, 0, 1, 1}));
  EXPECT_EQ(PointValues(out, "in_region"), (std::vector<double>{1, 1, 1, 1, 1}));
  // The counts from the contacts agree with the ones the writer stores per grain.
  EXPECT_EQ(PointValues(out, "contact_count"), PointValues(out, "coordination"));
  EXPECT_EQ(PointValues(out, "wall_contact_count"), PointValues(out, "wall_contacts"));
  EXPECT_NEAR(FieldValue(out, "cn"), sample_cn, tolerance);
  EXPECT_NEAR(FieldValue(out, "cn_mech"), sample_cn_mech, tolerance);
  EXPECT_EQ(FieldValue(out, "grains_in_region"), 5);
  EXPECT_EQ(FieldValue(out, "rattlers_in_region"), 3);
}

TEST(Coordination, BoxMeansOverTheGrainsInside) {
  const TinyAssembly a = MakeTinyAssembly();
  auto coordination = CoordinationOf(a);
  vtkNew<vtkBox> box;
  box->SetBounds(box_bounds);
  coordination->SetImplicitFunction(box);
  coordination->Update();
  vtkDataObject* out = coordination->GetOutputDataObject(0);
  EXPECT_EQ(PointValues(out, "in_region"), (std::vector<double>{1, 1, 0, 0, 0}));
  EXPECT_NEAR(FieldValue(out, "cn"), box_cn, tolerance);
  EXPECT_NEAR(FieldValue(out, "cn_mech"), box_cn_mech, tolerance);
  EXPECT_EQ(FieldValue(out, "grains_in_region"), 2);
  EXPECT_EQ(FieldValue(out, "rattlers_in_region"), 1);
}

TEST(Coordination, SphereMeansOverTheGrainsInside) {
  // Centre (0.45, 0.9, 0.6), radius 0.5: grain 0 (0.3 away) only; grain 2 is 0.6 away.
  const TinyAssembly a = MakeTinyAssembly();
  auto coordination = CoordinationOf(a);
  vtkNew<vtkSphere> sphere;
  sphere->SetCenter(0.45, 0.9, 0.6);
  sphere->SetRadius(0.5);
  coordination->SetImplicitFunction(sphere);
  coordination->Update();
  vtkDataObject* out = coordination->GetOutputDataObject(0);
  EXPECT_NEAR(FieldValue(out, "cn"), 2.0, tolerance);
  EXPECT_NEAR(FieldValue(out, "cn_mech"), 1.0, tolerance);
  EXPECT_EQ(FieldValue(out, "grains_in_region"), 1);
}

TEST(Coordination, MissingArrayIsAnErrorNamingIt) {
  const TinyAssembly a = MakeTinyAssembly();
  a.contacts->GetCellData()->RemoveArray("id_j");
  auto coordination = CoordinationOf(a);
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(coordination, log));
  EXPECT_NE(log->text.find("no array 'id_j'"), std::string::npos) << log->text;
}

TEST(Coordination, ContactWithAnUnknownGrainIsAnError) {
  const TinyAssembly a = MakeTinyAssembly();
  vtkIdTypeArray::SafeDownCast(a.contacts->GetCellData()->GetArray("id_j"))->SetValue(0, 99);
  auto coordination = CoordinationOf(a);
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(coordination, log));
  EXPECT_NE(log->text.find("names grain 99"), std::string::npos) << log->text;
}
}  // namespace quicksand::test
