#include "vtkQuicksandCoordination.h"

#include <algorithm>
#include <vector>

#include "quicksandArrays.h"
#include "quicksandContactCounts.h"
#include "quicksandDeterministicSum.h"
#include "quicksandRegion.h"
#include "vtkDataSet.h"
#include "vtkFieldData.h"
#include "vtkImplicitFunction.h"
#include "vtkInformation.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkUnsignedCharArray.h"

vtkStandardNewMacro(vtkQuicksandCoordination);
vtkCxxSetObjectMacro(vtkQuicksandCoordination, ImplicitFunction, vtkImplicitFunction);

namespace {
template <class Array, class Values>
void AddPointArray(vtkDataSet* grains, const char* name, const Values& values) {
  vtkNew<Array> array;
  array->SetName(name);
  array->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
  std::copy(values.begin(), values.end(), array->GetPointer(0));
  grains->GetPointData()->AddArray(array);
}
}  // namespace

vtkQuicksandCoordination::vtkQuicksandCoordination() {
  this->SetNumberOfInputPorts(2);
  this->SetGrainIdArrayName("id");
  this->SetFirstGrainArrayName("id_i");
  this->SetSecondGrainArrayName("id_j");
  this->SetWallArrayName("wall");
}

vtkQuicksandCoordination::~vtkQuicksandCoordination() {
  this->SetImplicitFunction(nullptr);
  this->SetGrainIdArrayName(nullptr);
  this->SetFirstGrainArrayName(nullptr);
  this->SetSecondGrainArrayName(nullptr);
  this->SetWallArrayName(nullptr);
}

void vtkQuicksandCoordination::SetContactsConnection(vtkAlgorithmOutput* output) {
  this->SetInputConnection(1, output);
}

void vtkQuicksandCoordination::SetContactsData(vtkDataObject* contacts) {
  this->SetInputData(1, contacts);
}

vtkMTimeType vtkQuicksandCoordination::GetMTime() {
  const vtkMTimeType own = this->Superclass::GetMTime();
  return this->ImplicitFunction ? std::max(own, this->ImplicitFunction->GetMTime()) : own;
}

int vtkQuicksandCoordination::FillInputPortInformation(int port, vtkInformation* info) {
  // The contacts may come as a composite of one dataset (ParaView's Extract Block); the grains
  // are taken block by block by the executive, as for any dataset filter.
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), port == 1 ? "vtkDataObject" : "vtkDataSet");
  return 1;
}

void vtkQuicksandCoordination::ReducePartialSums(double*, int) {}

int vtkQuicksandCoordination::RequestData(vtkInformation*, vtkInformationVector** inputVector,
                                          vtkInformationVector* outputVector) {
  vtkDataSet* grains = vtkDataSet::GetData(inputVector[0]);
  vtkDataSet* contacts =
      quicksand::filters::SingleDataSet(this, vtkDataObject::GetData(inputVector[1]), "contacts");
  vtkDataSet* output = vtkDataSet::GetData(outputVector);
  if (!contacts) {
    return 0;
  }
  output->ShallowCopy(grains);

  const vtkIdType n = grains->GetNumberOfPoints();
  vtkDataArray* ids = quicksand::filters::RequireArray(this, grains->GetPointData(), "grains point data",
                                              this->GrainIdArrayName, 1, n);
  quicksand::filters::ContactIds contact_ids;
  const bool found_contact_ids = contact_ids.Find(this, contacts, this->FirstGrainArrayName,
                                                  this->SecondGrainArrayName, this->WallArrayName);
  quicksand::filters::GrainContacts counts;
  if (!ids || !found_contact_ids || !quicksand::filters::CountContacts(this, ids, contact_ids, counts)) {
    return 0;
  }

  const quicksand::filters::Region region{this->WholeSample ? nullptr : this->ImplicitFunction};
  std::vector<unsigned char> in_region(static_cast<std::size_t>(n));
  vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType g = begin; g < end; ++g) {
      double x[3];
      grains->GetPoint(g, x);
      in_region[g] = region.Contains(x);
    }
  });
  quicksand::filters::CoordinationSum sum =
      quicksand::filters::DeterministicSum<quicksand::filters::CoordinationSum>(n, [&](vtkIdType g) {
        return in_region[g] ? quicksand::filters::GrainTerm(counts, g) : quicksand::filters::CoordinationSum{};
      });
  this->ReducePartialSums(sum.value.data(), quicksand::filters::CoordinationSum::size);

  AddPointArray<vtkIntArray>(output, "contact_count", counts.grains);
  AddPointArray<vtkIntArray>(output, "wall_contact_count", counts.walls);
  AddPointArray<vtkUnsignedCharArray>(output, "rattler", counts.rattler);
  AddPointArray<vtkUnsignedCharArray>(output, "in_region", in_region);

  const quicksand::filters::CoordinationMeasure m = quicksand::filters::MeasureCoordination(sum);
  vtkFieldData* fields = output->GetFieldData();
  quicksand::filters::SetFieldValue(fields, "cn", &m.cn, 1);
  quicksand::filters::SetFieldValue(fields, "cn_mech", &m.cn_mech, 1);
  quicksand::filters::SetFieldValue(fields, "grains_in_region", &sum.value[quicksand::filters::CoordinationSum::kGrains], 1);
  quicksand::filters::SetFieldValue(fields, "rattlers_in_region", &sum.value[quicksand::filters::CoordinationSum::kRattlers], 1);
  return 1;
}

void vtkQuicksandCoordination::PrintSelf(ostream& os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ImplicitFunction: " << this->ImplicitFunction << "\n";
  os << indent << "WholeSample: " << this->WholeSample << "\n";
  os << indent << "GrainIdArrayName: " << quicksand::filters::OrNone(this->GrainIdArrayName) << "\n";
  os << indent << "FirstGrainArrayName: " << quicksand::filters::OrNone(this->FirstGrainArrayName) << "\n";
  os << indent << "SecondGrainArrayName: " << quicksand::filters::OrNone(this->SecondGrainArrayName) << "\n";
  os << indent << "WallArrayName: " << quicksand::filters::OrNone(this->WallArrayName) << "\n";
}
