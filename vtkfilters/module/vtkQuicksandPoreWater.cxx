#include "vtkQuicksandPoreWater.h"

#include <algorithm>
#include <array>
#include <vector>

#include "quicksandArrays.h"
#include "quicksandDeterministicSum.h"
#include "quicksandRegion.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataSet.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkImplicitFunction.h"
#include "vtkInformation.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkSMPThreadLocalObject.h"
#include "vtkSMPTools.h"
#include "vtkUnsignedCharArray.h"

vtkStandardNewMacro(vtkQuicksandPoreWater);
vtkCxxSetObjectMacro(vtkQuicksandPoreWater, ImplicitFunction, vtkImplicitFunction);

namespace {
// sum u V, sum V, sum V0, cells.
struct WaterSum {
  static constexpr int size = 4;
  std::array<double, size> value{};
  WaterSum& operator+=(const WaterSum& other) {
    for (int k = 0; k < size; ++k) {
      value[k] += other.value[k];
    }
    return *this;
  }
};

// Which cells have their centroid (the mean of their points) inside the region.
std::vector<unsigned char> CellsInside(vtkDataSet* cells, const quicksand::filters::Region& region) {
  const vtkIdType n = cells->GetNumberOfCells();
  std::vector<unsigned char> inside(static_cast<std::size_t>(n), 1);
  if (region.IsWholeSample() || n == 0) {
    return inside;
  }
  vtkNew<vtkIdList> first;
  cells->GetCellPoints(0, first);  // VTK asks for a first call from one thread before threads share it
  vtkSMPThreadLocalObject<vtkIdList> points;
  vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
    vtkIdList* ids = points.Local();
    for (vtkIdType c = begin; c < end; ++c) {
      cells->GetCellPoints(c, ids);
      double centroid[3] = {0.0, 0.0, 0.0};
      for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) {
        double x[3];
        cells->GetPoint(ids->GetId(k), x);
        for (int a = 0; a < 3; ++a) {
          centroid[a] += x[a] / static_cast<double>(ids->GetNumberOfIds());
        }
      }
      inside[c] = region.Contains(centroid);
    }
  });
  return inside;
}
}  // namespace

vtkQuicksandPoreWater::vtkQuicksandPoreWater() {
  this->SetPressureArrayName("pore_pressure");
  this->SetVolumeArrayName("volume");
  this->SetReferenceVolumeArrayName("reference_volume");
}

vtkQuicksandPoreWater::~vtkQuicksandPoreWater() {
  this->SetImplicitFunction(nullptr);
  this->SetPressureArrayName(nullptr);
  this->SetVolumeArrayName(nullptr);
  this->SetReferenceVolumeArrayName(nullptr);
}

vtkMTimeType vtkQuicksandPoreWater::GetMTime() {
  const vtkMTimeType own = this->Superclass::GetMTime();
  return this->ImplicitFunction ? std::max(own, this->ImplicitFunction->GetMTime()) : own;
}

int vtkQuicksandPoreWater::FillInputPortInformation(int, vtkInformation* info) {
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataSet");
  return 1;
}

void vtkQuicksandPoreWater::ReducePartialSums(double*, int) {}

int vtkQuicksandPoreWater::RequestData(vtkInformation*, vtkInformationVector** inputVector,
                                       vtkInformationVector* outputVector) {
  vtkDataSet* cells = vtkDataSet::GetData(inputVector[0]);
  vtkDataSet* output = vtkDataSet::GetData(outputVector);
  output->ShallowCopy(cells);
  const vtkIdType n = cells->GetNumberOfCells();
  vtkCellData* data = cells->GetCellData();
  vtkDataArray* u = quicksand::filters::RequireArray(this, data, "pore cells' cell data", this->PressureArrayName, 1, n);
  vtkDataArray* v = quicksand::filters::RequireArray(this, data, "pore cells' cell data", this->VolumeArrayName, 1, n);
  vtkDataArray* v0 = quicksand::filters::RequireArray(this, data, "pore cells' cell data", this->ReferenceVolumeArrayName, 1, n);
  if (!u || !v || !v0) {
    return 0;
  }

  const quicksand::filters::Region region{this->WholeSample ? nullptr : this->ImplicitFunction};
  const std::vector<unsigned char> inside = CellsInside(cells, region);
  WaterSum sum = quicksand::filters::DeterministicSum<WaterSum>(n, [&](vtkIdType c) {
    WaterSum term;
    if (inside[c]) {
      const double volume = v->GetComponent(c, 0);
      term.value = {u->GetComponent(c, 0) * volume, volume, v0->GetComponent(c, 0), 1.0};
    }
    return term;
  });
  this->ReducePartialSums(sum.value.data(), WaterSum::size);

  vtkNew<vtkUnsignedCharArray> in_region;
  in_region->SetName("in_region");
  in_region->SetNumberOfValues(n);
  std::copy(inside.begin(), inside.end(), in_region->GetPointer(0));
  output->GetCellData()->AddArray(in_region);

  const double volume = sum.value[1], reference = sum.value[2];
  const double mean = volume != 0.0 ? sum.value[0] / volume : 0.0;
  const double strain = reference != 0.0 ? 1.0 - volume / reference : 0.0;
  vtkFieldData* fields = output->GetFieldData();
  quicksand::filters::SetFieldValue(fields, "pore_pressure_mean", &mean, 1);
  quicksand::filters::SetFieldValue(fields, "volumetric_strain", &strain, 1);
  quicksand::filters::SetFieldValue(fields, "water_volume", &volume, 1);
  quicksand::filters::SetFieldValue(fields, "cells_in_region", &sum.value[3], 1);
  return 1;
}

void vtkQuicksandPoreWater::PrintSelf(ostream& os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ImplicitFunction: " << this->ImplicitFunction << "\n";
  os << indent << "WholeSample: " << this->WholeSample << "\n";
  os << indent << "PressureArrayName: " << quicksand::filters::OrNone(this->PressureArrayName) << "\n";
  os << indent << "VolumeArrayName: " << quicksand::filters::OrNone(this->VolumeArrayName) << "\n";
  os << indent << "ReferenceVolumeArrayName: " << quicksand::filters::OrNone(this->ReferenceVolumeArrayName) << "\n";
}
