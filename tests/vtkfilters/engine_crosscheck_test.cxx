// The filters on a snapshot the engine wrote against the engine's own measurements of the same
// state (engine/core/measure.hpp): the Christoffersen stress over a box, a sphere and the whole sample
// (wall contacts included), p' and q, Cn and mechanical Cn, and the homogeneity measure (the
// central cube and a 3x3x3 window map, as a user would take them in ParaView). Relative 1e-9: the files hold every
// physical array in Float64, so what differs is the order of the sums.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>

#include "engine/core/measure.hpp"
#include "engine_run.hpp"
#include "filter_test_support.h"
#include "vtkBox.h"
#include "vtkCellData.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataSet.h"
#include "vtkInformation.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkQuicksandCoordination.h"
#include "vtkQuicksandStress.h"
#include "vtkQuicksandWindowMap.h"
#include "vtkSmartPointer.h"
#include "vtkSphere.h"
#include "vtkXMLMultiBlockDataReader.h"

namespace quicksand::test {
namespace {

constexpr double kRelative = 1e-9;

struct Snapshot {
  vtkSmartPointer<vtkDataSet> grains, contacts;
};

Snapshot read_snapshot(const std::filesystem::path& vtm) {
  vtkNew<vtkXMLMultiBlockDataReader> reader;
  reader->SetFileName(vtm.c_str());
  reader->Update();
  auto* blocks = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutput());
  Snapshot snapshot;
  for (unsigned b = 0; blocks && b < blocks->GetNumberOfBlocks(); ++b) {
    const std::string name = blocks->GetMetaData(b)->Get(vtkCompositeDataSet::NAME());
    auto* data = vtkDataSet::SafeDownCast(blocks->GetBlock(b));
    if (name == "grains") snapshot.grains = data;
    if (name == "contacts") snapshot.contacts = data;
  }
  EXPECT_TRUE(snapshot.grains && snapshot.contacts) << vtm << " lacks the grains or contacts block";
  return snapshot;
}

vtkSmartPointer<vtkImplicitFunction> function_of(const Region& region) {
  if (region.shape == Region::Shape::sphere) {
    auto sphere = vtkSmartPointer<vtkSphere>::New();
    sphere->SetCenter(region.centre.x, region.centre.y, region.centre.z);
    sphere->SetRadius(region.radius);
    return sphere;
  }
  auto box = vtkSmartPointer<vtkBox>::New();
  box->SetBounds(region.lo.x, region.hi.x, region.lo.y, region.hi.y, region.lo.z, region.hi.z);
  return box;
}

// The filter's stress, p' and q against the engine's tensor.
void expect_stress(vtkDataObject* out, const Eigen::Matrix3d& engine, const char* what) {
  Eigen::Matrix3d filter;
  for (int k = 0; k < 9; ++k) filter(k / 3, k % 3) = FieldValue(out, "effective_stress", k);
  ASSERT_GT(engine.norm(), 0.0) << what;
  EXPECT_LE((filter - engine).norm(), kRelative * engine.norm()) << what;
  const StressInvariants invariants_of_engine = invariants(engine);
  EXPECT_NEAR(FieldValue(out, "p_eff"), invariants_of_engine.p, kRelative * engine.norm()) << what;
  EXPECT_NEAR(FieldValue(out, "q_eff"), invariants_of_engine.q, kRelative * engine.norm()) << what;
}

class EngineCrossCheck : public ::testing::Test {
 protected:
  // One state and its files for the suite: stepping the packing is the costly part.
  static void SetUpTestSuite() {
    state_ = std::make_unique<Simulation>(stirred_packing());
    // One directory per process: CTest runs each test of this suite as a process of its own, in
    // parallel, and each writes the run anew.
    const auto dir = std::filesystem::path(::testing::TempDir()) /
                     ("quicksand_engine_crosscheck-" + std::to_string(getpid()));
    // A set-up that throws would make GoogleTest skip the tests, which CTest counts as passing:
    // keep the message and fail every test with it instead.
    try {
      snapshot_ = std::make_unique<Snapshot>(read_snapshot(write_run(*state_, dir)));
    } catch (const std::exception& e) {
      setup_error_ = e.what();
    }
  }
  void SetUp() override { ASSERT_TRUE(snapshot_) << "writing or reading the engine's run: " << setup_error_; }
  static void TearDownTestSuite() {
    snapshot_.reset();
    state_.reset();
  }
  static inline std::unique_ptr<Simulation> state_;
  static inline std::unique_ptr<Snapshot> snapshot_;
  static inline std::string setup_error_;
};

TEST_F(EngineCrossCheck, StressOverABoxAndASphere) {
  for (const Region& region : {central_box(*state_), central_sphere(*state_)}) {
    const char* what = region.shape == Region::Shape::box ? "box" : "sphere";
    vtkNew<vtkQuicksandStress> stress;
    stress->SetInputData(snapshot_->contacts);
    stress->SetImplicitFunction(function_of(region));
    stress->Update();
    vtkDataObject* out = stress->GetOutputDataObject(0);
    EXPECT_GT(FieldValue(out, "contacts_in_region"), 100) << what;
    EXPECT_NEAR(FieldValue(out, "region_volume"), region.volume(), kRelative * region.volume());
    expect_stress(out, contact_stress(*state_, region), what);
  }
}

TEST_F(EngineCrossCheck, WholeSampleStressWithWallContacts) {
  vtkNew<vtkQuicksandStress> stress;
  stress->SetInputData(snapshot_->contacts);
  stress->Update();
  vtkDataObject* out = stress->GetOutputDataObject(0);
  EXPECT_NEAR(FieldValue(out, "region_volume"), state_->box.volume(),
              kRelative * state_->box.volume());
  expect_stress(out, contact_stress(*state_, /*with_walls=*/true), "whole sample");
}

// Guard: the filter and the engine count the same touching pairs; the count's definition is
// verified by hand values (Coordination.WholeSampleAsTheEngineDefinesIt).
TEST_F(EngineCrossCheck, CoordinationOfTheWholeSample) {
  vtkNew<vtkQuicksandCoordination> filter;
  filter->SetInputData(snapshot_->grains);
  filter->SetContactsData(snapshot_->contacts);
  filter->Update();
  vtkDataObject* out = filter->GetOutputDataObject(0);
  const Coordination engine = coordination(*state_);
  ASSERT_GT(engine.cn, 1.0);
  EXPECT_NEAR(FieldValue(out, "cn"), engine.cn, kRelative * engine.cn);
  EXPECT_NEAR(FieldValue(out, "cn_mech"), engine.cn_mech, kRelative * engine.cn_mech);
  EXPECT_EQ(FieldValue(out, "rattlers_in_region"), static_cast<double>(engine.rattlers));
  // Per grain, the counts from the contacts equal the ones the writer took from the engine.
  auto* grains = vtkDataSet::SafeDownCast(out)->GetPointData();
  for (vtkIdType g = 0; g < vtkDataSet::SafeDownCast(out)->GetNumberOfPoints(); ++g) {
    ASSERT_EQ(grains->GetArray("contact_count")->GetComponent(g, 0),
              grains->GetArray("coordination")->GetComponent(g, 0))
        << "grain " << g;
    ASSERT_EQ(grains->GetArray("wall_contact_count")->GetComponent(g, 0),
              grains->GetArray("wall_contacts")->GetComponent(g, 0))
        << "grain " << g;
  }
}

// The run.json homogeneity of the state from the filters: the Stress filter over the central cube
// (half the box's side) against the whole sample, and the Window Map's 27 windows over the box
// inset by one largest grain diameter (docs/physics.md section 4, "Homogeneity").
TEST_F(EngineCrossCheck, HomogeneityFromTheFilters) {
  const Homogeneity engine = homogeneity(*state_);
  auto filter_p = [&](vtkImplicitFunction* region) {
    vtkNew<vtkQuicksandStress> stress;
    stress->SetInputData(snapshot_->contacts);
    if (region) stress->SetImplicitFunction(region);
    stress->Update();
    return FieldValue(stress->GetOutputDataObject(0), "p_eff");
  };
  const double whole = filter_p(nullptr), centre = filter_p(function_of(central_box(*state_)));
  EXPECT_NEAR(whole, engine.whole, kRelative * engine.whole);
  EXPECT_NEAR(centre, engine.centre, kRelative * engine.whole);
  EXPECT_NEAR(centre / whole, engine.centre_ratio(), kRelative);

  double r_max = 0.0;
  for (double r : state_->grains.radius) r_max = std::max(r_max, r);
  const Bounds b = state_->box.bounds();
  vtkNew<vtkQuicksandWindowMap> map;
  map->SetInputData(snapshot_->grains);
  map->SetContactsData(snapshot_->contacts);
  map->SetWindowCount(3, 3, 3);
  map->SetOverlap(0.0);
  map->SetBounds(b.lo.x + 2 * r_max, b.hi.x - 2 * r_max, b.lo.y + 2 * r_max, b.hi.y - 2 * r_max,
                 b.lo.z + 2 * r_max, b.hi.z - 2 * r_max);
  map->Update();
  vtkDataArray* p = vtkDataSet::SafeDownCast(map->GetOutputDataObject(0))->GetCellData()->GetArray("p_eff");
  ASSERT_TRUE(p);
  ASSERT_EQ(p->GetNumberOfTuples(), 27);
  for (int w = 0; w < 27; ++w)
    EXPECT_NEAR(p->GetComponent(w, 0), engine.windows[w], kRelative * engine.whole) << "window " << w;
}

}  // namespace
}  // namespace quicksand::test
