#include "vtkQuicksandStress.h"

#include <algorithm>

#include "quicksandArrays.h"
#include "quicksandContactStress.h"
#include "quicksandDeterministicSum.h"
#include "quicksandRegion.h"
#include "vtkDataArray.h"
#include "vtkDataSet.h"
#include "vtkFieldData.h"
#include "vtkImplicitFunction.h"
#include "vtkInformation.h"
#include "vtkObjectFactory.h"

vtkStandardNewMacro(vtkQuicksandStress);
vtkCxxSetObjectMacro(vtkQuicksandStress, ImplicitFunction, vtkImplicitFunction);

vtkQuicksandStress::vtkQuicksandStress() {
  this->SetContactPointArrayName("contact_point");
  this->SetBranchArrayName("branch");
  this->SetNormalForceArrayName("normal_force");
  this->SetTangentialForceArrayName("tangential_force");
  this->SetWallArrayName("wall");
  this->SetBoxSizeArrayName("box_size");
}

vtkQuicksandStress::~vtkQuicksandStress() {
  this->SetImplicitFunction(nullptr);
  this->SetContactPointArrayName(nullptr);
  this->SetBranchArrayName(nullptr);
  this->SetNormalForceArrayName(nullptr);
  this->SetTangentialForceArrayName(nullptr);
  this->SetWallArrayName(nullptr);
  this->SetBoxSizeArrayName(nullptr);
}

vtkMTimeType vtkQuicksandStress::GetMTime() {
  const vtkMTimeType own = this->Superclass::GetMTime();
  return this->ImplicitFunction ? std::max(own, this->ImplicitFunction->GetMTime()) : own;
}

int vtkQuicksandStress::FillInputPortInformation(int, vtkInformation* info) {
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataSet");
  return 1;
}

void vtkQuicksandStress::ReducePartialSums(double*, int) {}

int vtkQuicksandStress::RequestData(vtkInformation*, vtkInformationVector** inputVector,
                                    vtkInformationVector* outputVector) {
  vtkDataSet* contacts = vtkDataSet::GetData(inputVector[0]);
  vtkDataSet* output = vtkDataSet::GetData(outputVector);
  output->ShallowCopy(contacts);

  quicksand::filters::ContactForces forces;
  if (!forces.Find(this, contacts, this->ContactPointArrayName, this->BranchArrayName,
                   this->NormalForceArrayName, this->TangentialForceArrayName,
                   this->WallArrayName)) {
    return 0;
  }
  const quicksand::filters::Region region{this->WholeSample ? nullptr : this->ImplicitFunction};

  double volume = 0.0;
  if (region.IsWholeSample()) {
    vtkDataArray* box = quicksand::filters::RequireArray(
        this, contacts->GetFieldData(), "contacts field data", this->BoxSizeArrayName, 3, 1);
    if (!box) {
      return 0;
    }
    volume = box->GetComponent(0, 0) * box->GetComponent(0, 1) * box->GetComponent(0, 2);
  } else {
    volume = quicksand::filters::EnclosedVolume(region.function);
    if (volume <= 0.0) {
      volume = this->Volume;
    }
  }
  if (!(volume > 0.0)) {
    vtkErrorMacro("No volume to divide by: "
                  << (region.IsWholeSample()
                          ? "the box size gives none"
                          : "the volume of this implicit function is not computed (only a "
                            "box's or a sphere's is); set Volume"));
    return 0;
  }

  // The whole sample counts every contact, wall contacts included; a sub-volume only the
  // grain-grain contacts whose contact point lies inside (engine/core/measure.cpp).
  quicksand::filters::StressSum sum = quicksand::filters::DeterministicSum<quicksand::filters::StressSum>(
      contacts->GetNumberOfCells(), [&](vtkIdType c) {
        if (!region.IsWholeSample()) {
          double x[3];
          forces.ContactPoint(c, x);
          if (forces.IsWall(c) || !region.Contains(x)) {
            return quicksand::filters::StressSum{};
          }
        }
        return quicksand::filters::ContactTerm(forces, c);
      });
  this->ReducePartialSums(sum.value.data(), quicksand::filters::StressSum::size);

  const quicksand::filters::StressMeasure m = quicksand::filters::MeasureStress(sum, volume);
  vtkFieldData* fields = output->GetFieldData();
  quicksand::filters::SetFieldValue(fields, "effective_stress", m.sigma.data(), 9);
  quicksand::filters::SetFieldValue(fields, "principal_stress", m.principal.data(), 3);
  quicksand::filters::SetFieldValue(fields, "p_eff", &m.p, 1);
  quicksand::filters::SetFieldValue(fields, "q_eff", &m.q, 1);
  quicksand::filters::SetFieldValue(fields, "region_volume", &volume, 1);
  quicksand::filters::SetFieldValue(fields, "contacts_in_region", &sum.value[quicksand::filters::StressSum::kContacts], 1);
  return 1;
}

void vtkQuicksandStress::PrintSelf(ostream& os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ImplicitFunction: " << this->ImplicitFunction << "\n";
  os << indent << "WholeSample: " << this->WholeSample << "\n";
  os << indent << "Volume: " << this->Volume << "\n";
  os << indent << "ContactPointArrayName: " << quicksand::filters::OrNone(this->ContactPointArrayName)
     << "\n";
  os << indent << "BranchArrayName: " << quicksand::filters::OrNone(this->BranchArrayName) << "\n";
  os << indent << "NormalForceArrayName: " << quicksand::filters::OrNone(this->NormalForceArrayName) << "\n";
  os << indent << "TangentialForceArrayName: " << quicksand::filters::OrNone(this->TangentialForceArrayName)
     << "\n";
  os << indent << "WallArrayName: " << quicksand::filters::OrNone(this->WallArrayName) << "\n";
  os << indent << "BoxSizeArrayName: " << quicksand::filters::OrNone(this->BoxSizeArrayName) << "\n";
}
