// vtkQuicksandStress against the tiny assembly's hand-computed sums (tiny_assembly.h).
#include "filter_test_support.h"
#include "tiny_assembly.h"

#include "vtkQuicksandStress.h"

#include "vtkBox.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPlane.h"
#include "vtkSphere.h"
#include "vtkTransform.h"

#include <cmath>

namespace quicksand::test
{
namespace
{
// The expected stress from a hand-computed f (outer) b sum: its symmetric part over V, p the
// trace over 3 and q = sqrt(3 J2), which equals Eq. 2's principal-value form without needing
// the eigenvalues (the filter goes through them).
struct Expected
{
  double sigma[9];
  double p, q;
};
Expected FromSum(const double sum[9], double volume)
{
  Expected e{};
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      e.sigma[3 * a + b] = 0.5 * (sum[3 * a + b] + sum[3 * b + a]) / volume;
    }
  }
  e.p = (e.sigma[0] + e.sigma[4] + e.sigma[8]) / 3.0;
  double dev2 = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      const double d = e.sigma[3 * a + b] - (a == b ? e.p : 0.0);
      dev2 += d * d;
    }
  }
  e.q = std::sqrt(1.5 * dev2);
  return e;
}

void ExpectStress(vtkDataObject* out, const Expected& e, double volume, double contacts)
{
  for (int k = 0; k < 9; ++k)
  {
    EXPECT_NEAR(FieldValue(out, "effective_stress", k), e.sigma[k], tolerance) << "component " << k;
  }
  EXPECT_NEAR(FieldValue(out, "p_eff"), e.p, tolerance);
  EXPECT_NEAR(FieldValue(out, "q_eff"), e.q, tolerance);
  EXPECT_NEAR(FieldValue(out, "region_volume"), volume, tolerance);
  EXPECT_EQ(FieldValue(out, "contacts_in_region"), contacts);
  const double s1 = FieldValue(out, "principal_stress", 0), s2 = FieldValue(out, "principal_stress", 1),
               s3 = FieldValue(out, "principal_stress", 2);
  EXPECT_GE(s1, s2);
  EXPECT_GE(s2, s3);
  EXPECT_NEAR(s1 + s2 + s3, 3.0 * e.p, tolerance);
}

// Row = force component, column = branch component (tiny_assembly.h).
// Every contact, walls included: c0 + c1 + c2 + c3 + c4.
constexpr double all_contacts[9] = { 2.7, 0.0, 0.0, 0.36, 2.7, 0.0, 0.0, -0.9, 0.32 };
// The two grain-grain contacts c0 + c1.
constexpr double grain_contacts[9] = { 1.8, 0.0, 0.0, 0.45, 2.7, 0.0, 0.0, -0.9, 0.0 };
// c1 alone.
constexpr double c1_alone[9] = { 0.0, 0.0, 0.0, 0.0, 2.7, 0.0, 0.0, -0.9, 0.0 };
// The box [0, 1.4] x [0, 1.2] x [0, 1.2] holds the contact points of c0, c1 and the wall
// contact c2 (a sub-volume leaves wall contacts out, as the engine).
constexpr double box_bounds[6] = { 0.0, 1.4, 0.0, 1.2, 0.0, 1.2 };
constexpr double box_volume = 1.4 * 1.2 * 1.2;

vtkNew<vtkQuicksandStress> StressOf(const TinyAssembly& a)
{
  vtkNew<vtkQuicksandStress> stress;
  stress->SetInputData(a.contacts);
  return stress;
}
}

TEST(Stress, WholeSampleCountsWallContactsOverTheBoxVolume)
{
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  stress->Update();
  ExpectStress(stress->GetOutputDataObject(0), FromSum(all_contacts, sample_volume), sample_volume, 5);
  // By hand: sigma_xx = sigma_yy = 2.7 / 10, sigma_zz = 0.032, p = 0.572 / 3.
  EXPECT_NEAR(FieldValue(stress->GetOutputDataObject(0), "p_eff"), 0.572 / 3.0, tolerance);
}

TEST(Stress, WholeSampleSwitchIgnoresTheFunction)
{
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  vtkNew<vtkSphere> sphere;
  stress->SetImplicitFunction(sphere);
  stress->WholeSampleOn();
  stress->Update();
  ExpectStress(stress->GetOutputDataObject(0), FromSum(all_contacts, sample_volume), sample_volume, 5);
}

TEST(Stress, BoxCountsGrainContactsInsideOverItsVolume)
{
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  vtkNew<vtkBox> box;
  box->SetBounds(box_bounds);
  stress->SetImplicitFunction(box);
  stress->Update();
  ExpectStress(stress->GetOutputDataObject(0), FromSum(grain_contacts, box_volume), box_volume, 2);
}

TEST(Stress, SphereCountsGrainContactsInsideOverItsVolume)
{
  // Centre (0.45, 0.9, 0.6), radius 0.5: c1's point is 0.15 away, c0's 0.54.
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  vtkNew<vtkSphere> sphere;
  sphere->SetCenter(0.45, 0.9, 0.6);
  sphere->SetRadius(0.5);
  stress->SetImplicitFunction(sphere);
  stress->Update();
  const double volume = vtkMath::Pi() / 6.0;  // 4/3 pi 0.5^3
  ExpectStress(stress->GetOutputDataObject(0), FromSum(c1_alone, volume), volume, 1);
}

TEST(Stress, TransformedUnitBoxHasTheVolumeItCoversInTheWorld)
{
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
  ExpectStress(stress->GetOutputDataObject(0), FromSum(grain_contacts, box_volume), box_volume, 2);
}

TEST(Stress, OtherFunctionsUseTheGivenVolume)
{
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
  ExpectStress(stress->GetOutputDataObject(0), FromSum(grain_contacts, 5.0), 5.0, 2);
}

TEST(Stress, MissingArrayIsAnErrorNamingIt)
{
  const TinyAssembly a = MakeTinyAssembly();
  a.contacts->GetCellData()->RemoveArray("branch");
  auto stress = StressOf(a);
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(stress, log));
  EXPECT_NE(log->text.find("no array 'branch'"), std::string::npos) << log->text;
}

TEST(Stress, WrongTypeArrayIsAnErrorNamingIt)
{
  const TinyAssembly a = MakeTinyAssembly();
  auto stress = StressOf(a);
  stress->SetNormalForceArrayName("overlap");  // one component, not a vector
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(stress, log));
  EXPECT_NE(log->text.find("'overlap'"), std::string::npos) << log->text;
  EXPECT_NE(log->text.find("expected a numeric array with 3"), std::string::npos) << log->text;
}

TEST(Stress, WholeSampleNeedsTheBoxDimensions)
{
  const TinyAssembly a = MakeTinyAssembly();
  a.contacts->GetFieldData()->RemoveArray("box_size");
  auto stress = StressOf(a);
  vtkNew<ErrorLog> log;
  EXPECT_FALSE(RunFilter(stress, log));
  EXPECT_NE(log->text.find("'box_size'"), std::string::npos) << log->text;
}
}
