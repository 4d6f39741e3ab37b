// vtkQuicksandStress against the tiny assembly's hand-computed sums (tiny_assembly.h).
#include "filter_test_support.h"
#include "tiny_assembly.h"
#include "vtkBox.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPlane.h"
#include "vtkQuicksandStress.h"
#include "vtkSphere.h"
#include "vtkTransform.h"

namespace quicksand::test {
namespace {
void ExpectStress(vtkDataObject* out, const HandStress& e, double volume, double contacts) {
  for (int k = 0; k < 9; ++k) {
    EXPECT_NEAR(FieldValue(out, "effective_stress", k), e.sigma[k], tolerance) << "component " << k;
  }
  EXPECT_NEAR(FieldValue(out, "p_eff"), e.p, tolerance);
  EXPECT_NEAR(FieldValue(out, "q_eff"), e.q, tolerance);
  EXPECT_NEAR(FieldValue(out, "region_volume"), volume, tolerance);
  EXPECT_EQ(FieldValue(out, "contacts_in_region"), contacts);
  const double s1 = FieldValue(out, "principal_stress", 0),
               s2 = FieldValue(out, "principal_stress", 1),
               s3 = FieldValue(out, "principal_stress", 2);
  EXPECT_GE(s1, s2);
  EXPECT_GE(s2, s3);
  EXPECT_NEAR(s1 + s2 + s3, 3.0 * e.p, tolerance);
}

vtkNew<vtkQuicksandStress> StressOf(const TinyAssembly& a) {
  vtkNew<vtkQuicksandStress> stress;
  stress->SetInputData(a.contacts);
  return stress;
}
}  // namespace

TEST(Stress, WholeSampleCountsWallContactsOverTheBoxVolume) {
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  stress->Update();
  ExpectStress(stress->GetOutputDataObject(0), StressFromSum(all_contacts_fb, sample_volume),
               sample_volume, 5);
  // By hand: sigma_xx = sigma_yy = 2.7 / 10, sigma_zz = 0.032, p = 0.572 / 3.
  EXPECT_NEAR(FieldValue(stress->GetOutputDataObject(0), "p_eff"), 0.572 / 3.0, tolerance);
}

TEST(Stress, WholeSampleSwitchIgnoresTheFunction) {
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  vtkNew<vtkSphere> sphere;
  stress->SetImplicitFunction(sphere);
  stress->WholeSampleOn();
  stress->Update();
  ExpectStress(stress->GetOutputDataObject(0), StressFromSum(all_contacts_fb, sample_volume),
               sample_volume, 5);
}

TEST(Stress, BoxCountsGrainContactsInsideOverItsVolume) {
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  vtkNew<vtkBox> box;
  box->SetBounds(box_bounds);
  stress->SetImplicitFunction(box);
  stress->Update();
  ExpectStress(stress->GetOutputDataObject(0), StressFromSum(grain_contacts_fb, box_volume),
               box_volume, 2);
}

TEST(Stress, SphereCountsGrainContactsInsideOverItsVolume) {
  // Centre (0.45, 0.9, 0.6), radius 0.5: c1's point is 0.15 away, c0's 0.54.
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  vtkNew<vtkSphere> sphere;
  sphere->SetCenter(0.45, 0.9, 0.6);
  sphere->SetRadius(0.5);
  stress->SetImplicitFunction(sphere);
  stress->Update();
  const double volume = vtkMath::Pi() / 6.0;  // 4/3 pi 0.5^3
  ExpectStress(stress->GetOutputDataObject(0), StressFromSum(c1_fb, volume), volume, 1);
}

TEST(Stress, TransformedUnitBoxHasTheVolumeItCoversInTheWorld) {
  // ParaView's Box: a unit box under a transform from world to box coordinates.
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  vtkNew<vtkBox> box;
  box->SetBounds(0.0, 1.0, 0.0, 1.0, 0.0, 1.0);
  vtkNew<vtkTransform> to_unit;
  to_unit->Scale(1.0 / 1.4, 1.0 / 1.2, 1.0 / 1.2);
  box->SetTransform(to_unit);
  stress->SetImplicitFunction(box);
  stress->Update();
  ExpectStress(stress->GetOutputDataObject(0), StressFromSum(grain_contacts_fb, box_volume),
               box_volume, 2);
}

TEST(Stress, OtherFunctionsUseTheGivenVolume) {
  // The half space x <= 1 holds c0 (x = 0.9) and c1 (x = 0.45).
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  vtkNew<vtkPlane> plane;
  plane->SetOrigin(1.0, 0.0, 0.0);
  plane->SetNormal(1.0, 0.0, 0.0);
  stress->SetImplicitFunction(plane);
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(stress, log));
  EXPECT_NE(log->text.find("set Volume"), std::string::npos) << log->text;

  stress->SetVolume(5.0);
  stress->Update();
  ExpectStress(stress->GetOutputDataObject(0), StressFromSum(grain_contacts_fb, 5.0), 5.0, 2);
}

TEST(Stress, MissingArrayIsAnErrorNamingIt) {
  const TinyAssembly a = MakeTinyAssembly();
  a.contacts->GetCellData()->RemoveArray("branch");
  auto stress = StressOf(a);
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(stress, log));
  EXPECT_NE(log->text.find("no array 'branch'"), std::string::npos) << log->text;
}

TEST(Stress, WrongTypeArrayIsAnErrorNamingIt) {
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  stress->SetNormalForceArrayName("overlap");  // one component, not a vector
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(stress, log));
  EXPECT_NE(log->text.find("'overlap'"), std::string::npos) << log->text;
  EXPECT_NE(log->text.find("expected a numeric array with 3"), std::string::npos) << log->text;
}

TEST(Stress, WholeSampleNeedsTheBoxDimensions) {
  const TinyAssembly a = MakeTinyAssembly();
  a.contacts->GetFieldData()->RemoveArray("box_size");
  auto stress = StressOf(a);
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(stress, log));
  EXPECT_NE(log->text.find("'box_size'"), std::string::npos) << log->text;
}
}  // namespace quicksand::test
