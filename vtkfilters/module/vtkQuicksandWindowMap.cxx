#include "vtkQuicksandWindowMap.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "quicksandArrays.h"
#include "quicksandContactCounts.h"
#include "quicksandContactStress.h"
#include "vtkCellData.h"
#include "vtkDataSet.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkStreamingDemandDrivenPipeline.h"

vtkStandardNewMacro(vtkQuicksandWindowMap);

namespace {
// The windows: per axis `count` closed intervals [lo + k stride, lo + k stride + size].
struct WindowGrid {
  int count[3];
  double lo[3], size[3], stride[3];

  // `given_size` 0 along an axis: the size that makes neighbours share `overlap` of a window.
  WindowGrid(const int windows[3], double overlap, const double given_size[3],
             const double bounds[6]) {
    for (int a = 0; a < 3; ++a) {
      count[a] = windows[a];
      lo[a] = bounds[2 * a];
      const double length = bounds[2 * a + 1] - bounds[2 * a];
      size[a] = given_size[a] > 0.0 ? given_size[a]
                : count[a] > 1      ? length / (count[a] - (count[a] - 1) * overlap)
                                    : length;
      stride[a] = count[a] > 1 ? (length - size[a]) / (count[a] - 1) : size[a];
    }
  }
  double Overlap(int a) const { return 1.0 - stride[a] / size[a]; }
  vtkIdType Windows() const { return static_cast<vtkIdType>(count[0]) * count[1] * count[2]; }
  double Volume() const { return size[0] * size[1] * size[2]; }

  // The windows (in VTK cell order, x fastest) whose closed box holds x; the same inclusive
  // test as vtkBox, so a window measures what a box filter with its bounds measures.
  template <class Visit>
  void ForEachWindowHolding(const double x[3], const Visit& visit) const {
    int first[3], last[3];
    for (int a = 0; a < 3; ++a) {
      // Candidates from the division, widened by one for rounding, then the exact test.
      const double from = (x[a] - lo[a]) / stride[a];
      first[a] = std::max(0, static_cast<int>(std::floor(from - size[a] / stride[a])) - 1);
      last[a] = std::min(count[a] - 1, static_cast<int>(std::floor(from)) + 1);
      while (first[a] <= last[a] && !(x[a] <= lo[a] + first[a] * stride[a] + size[a])) {
        ++first[a];
      }
      while (last[a] >= first[a] && !(x[a] >= lo[a] + last[a] * stride[a])) {
        --last[a];
      }
      if (first[a] > last[a]) {
        return;
      }
    }
    for (int k = first[2]; k <= last[2]; ++k) {
      for (int j = first[1]; j <= last[1]; ++j) {
        for (int i = first[0]; i <= last[0]; ++i) {
          visit(i + static_cast<vtkIdType>(count[0]) * (j + static_cast<vtkIdType>(count[1]) * k));
        }
      }
    }
  }
};

// What falls into each window: its contacts and grains, in input order.
using Buckets = std::vector<std::vector<vtkIdType>>;

vtkDoubleArray* AddCellArray(vtkImageData* image, const char* name, int components) {
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(image->GetNumberOfCells());
  image->GetCellData()->AddArray(array);
  return array;
}
}  // namespace

vtkQuicksandWindowMap::vtkQuicksandWindowMap() {
  this->SetNumberOfInputPorts(2);
  this->SetGrainIdArrayName("id");
  this->SetFirstGrainArrayName("id_i");
  this->SetSecondGrainArrayName("id_j");
  this->SetWallArrayName("wall");
  this->SetContactPointArrayName("contact_point");
  this->SetBranchArrayName("branch");
  this->SetNormalForceArrayName("normal_force");
  this->SetTangentialForceArrayName("tangential_force");
}

vtkQuicksandWindowMap::~vtkQuicksandWindowMap() {
  this->SetGrainIdArrayName(nullptr);
  this->SetFirstGrainArrayName(nullptr);
  this->SetSecondGrainArrayName(nullptr);
  this->SetWallArrayName(nullptr);
  this->SetContactPointArrayName(nullptr);
  this->SetBranchArrayName(nullptr);
  this->SetNormalForceArrayName(nullptr);
  this->SetTangentialForceArrayName(nullptr);
}

void vtkQuicksandWindowMap::SetContactsConnection(vtkAlgorithmOutput* output) {
  this->SetInputConnection(1, output);
}

void vtkQuicksandWindowMap::SetContactsData(vtkDataObject* contacts) {
  this->SetInputData(1, contacts);
}

int vtkQuicksandWindowMap::FillInputPortInformation(int port, vtkInformation* info) {
  // The contacts may come as a composite of one dataset (ParaView's Extract Block); the grains
  // are taken block by block by the executive, as for any dataset filter.
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), port == 1 ? "vtkDataObject" : "vtkDataSet");
  return 1;
}

void vtkQuicksandWindowMap::ReducePartialSums(double*, vtkIdType) {}

int vtkQuicksandWindowMap::RequestInformation(vtkInformation*, vtkInformationVector**,
                                              vtkInformationVector* outputVector) {
  // One cell per window; origin and spacing follow the data's bounds and are set in RequestData.
  const int extent[6] = {0, std::max(1, this->WindowCount[0]), 0, std::max(1, this->WindowCount[1]),
                         0, std::max(1, this->WindowCount[2])};
  outputVector->GetInformationObject(0)->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(),
                                             extent, 6);
  return 1;
}

int vtkQuicksandWindowMap::RequestData(vtkInformation*, vtkInformationVector** inputVector,
                                       vtkInformationVector* outputVector) {
  vtkDataSet* grains = vtkDataSet::GetData(inputVector[0]);
  vtkDataSet* contacts =
      quicksand::filters::SingleDataSet(this, vtkDataObject::GetData(inputVector[1]), "contacts");
  vtkImageData* image = vtkImageData::GetData(outputVector);
  if (!contacts) {
    return 0;
  }
  if (this->WindowCount[0] < 1 || this->WindowCount[1] < 1 || this->WindowCount[2] < 1) {
    vtkErrorMacro("WindowCount must be at least 1 along each axis.");
    return 0;
  }

  quicksand::filters::ContactForces forces;
  quicksand::filters::ContactIds contact_ids;
  const bool found_forces =
      forces.Find(this, contacts, this->ContactPointArrayName, this->BranchArrayName,
                  this->NormalForceArrayName, this->TangentialForceArrayName, this->WallArrayName);
  const bool found_ids = contact_ids.Find(this, contacts, this->FirstGrainArrayName,
                                          this->SecondGrainArrayName, this->WallArrayName);
  vtkDataArray* ids =
      quicksand::filters::RequireArray(this, grains->GetPointData(), "grains point data",
                              this->GrainIdArrayName, 1, grains->GetNumberOfPoints());
  quicksand::filters::GrainContacts counts;
  if (!found_forces || !found_ids || !ids ||
      !quicksand::filters::CountContacts(this, ids, contact_ids, counts)) {
    return 0;
  }

  double bounds[6];
  std::copy(this->Bounds, this->Bounds + 6, bounds);
  if (bounds[0] > bounds[1] || bounds[2] > bounds[3] || bounds[4] > bounds[5]) {
    grains->GetBounds(bounds);
  }
  if (!(bounds[0] < bounds[1] && bounds[2] < bounds[3] && bounds[4] < bounds[5])) {
    vtkErrorMacro("The windows need a region of positive extent along each axis; the bounds are "
                  << bounds[0] << " " << bounds[1] << " " << bounds[2] << " " << bounds[3] << " "
                  << bounds[4] << " " << bounds[5] << ".");
    return 0;
  }
  for (int a = 0; a < 3; ++a) {
    // Several windows of the region's whole length would all be the same window.
    const double length = bounds[2 * a + 1] - bounds[2 * a];
    const bool several = this->WindowCount[a] > 1;
    if (this->WindowSize[a] > length || (several && this->WindowSize[a] >= length)) {
      vtkErrorMacro("WindowSize " << this->WindowSize[a] << " along axis " << a << " must be "
                                  << (several ? "below" : "at most") << " the region's length "
                                  << length << ".");
      return 0;
    }
  }
  const WindowGrid grid(this->WindowCount, this->Overlap, this->WindowSize, bounds);
  const vtkIdType windows = grid.Windows();

  // Bucketing is one serial pass of index appends; the sums over the buckets run in parallel,
  // each window adding its contacts in input order, so the result is the same on any thread count.
  Buckets window_contacts(windows), window_grains(windows);
  for (vtkIdType c = 0, n = contacts->GetNumberOfCells(); c < n; ++c) {
    if (forces.IsWall(c)) {
      continue;
    }
    double x[3];
    forces.ContactPoint(c, x);
    grid.ForEachWindowHolding(x, [&](vtkIdType w) { window_contacts[w].push_back(c); });
  }
  for (vtkIdType g = 0, n = grains->GetNumberOfPoints(); g < n; ++g) {
    double x[3];
    grains->GetPoint(g, x);
    grid.ForEachWindowHolding(x, [&](vtkIdType w) { window_grains[w].push_back(g); });
  }

  constexpr int per_window = quicksand::filters::StressSum::size + quicksand::filters::CoordinationSum::size;
  std::vector<double> sums(static_cast<std::size_t>(windows * per_window));
  vtkSMPTools::For(0, windows, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType w = begin; w < end; ++w) {
      quicksand::filters::StressSum stress;
      for (vtkIdType c : window_contacts[w]) {
        stress += quicksand::filters::ContactTerm(forces, c);
      }
      quicksand::filters::CoordinationSum coordination;
      for (vtkIdType g : window_grains[w]) {
        coordination += quicksand::filters::GrainTerm(counts, g);
      }
      auto out = sums.begin() + w * per_window;
      out = std::copy(stress.value.begin(), stress.value.end(), out);
      std::copy(coordination.value.begin(), coordination.value.end(), out);
    }
  });
  this->ReducePartialSums(sums.data(), static_cast<vtkIdType>(sums.size()));

  image->SetExtent(0, grid.count[0], 0, grid.count[1], 0, grid.count[2]);
  double origin[3];
  for (int a = 0; a < 3; ++a) {
    origin[a] = grid.lo[a] + 0.5 * (grid.size[a] - grid.stride[a]);
  }
  image->SetOrigin(origin);
  image->SetSpacing(grid.stride[0], grid.stride[1], grid.stride[2]);

  vtkDoubleArray* sigma = AddCellArray(image, "effective_stress", 9);
  vtkDoubleArray* principal = AddCellArray(image, "principal_stress", 3);
  vtkDoubleArray* p = AddCellArray(image, "p_eff", 1);
  vtkDoubleArray* q = AddCellArray(image, "q_eff", 1);
  vtkDoubleArray* cn = AddCellArray(image, "cn", 1);
  vtkDoubleArray* cn_mech = AddCellArray(image, "cn_mech", 1);
  vtkDoubleArray* contact_count = AddCellArray(image, "contacts", 1);
  vtkDoubleArray* grain_count = AddCellArray(image, "grains", 1);
  const double volume = grid.Volume();
  vtkSMPTools::For(0, windows, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType w = begin; w < end; ++w) {
      quicksand::filters::StressSum stress;
      quicksand::filters::CoordinationSum coordination;
      auto in = sums.begin() + w * per_window;
      std::copy(in, in + quicksand::filters::StressSum::size, stress.value.begin());
      std::copy(in + quicksand::filters::StressSum::size, in + per_window, coordination.value.begin());
      const quicksand::filters::StressMeasure s = quicksand::filters::MeasureStress(stress, volume);
      const quicksand::filters::CoordinationMeasure c = quicksand::filters::MeasureCoordination(coordination);
      sigma->SetTypedTuple(w, s.sigma.data());
      principal->SetTypedTuple(w, s.principal.data());
      p->SetValue(w, s.p);
      q->SetValue(w, s.q);
      cn->SetValue(w, c.cn);
      cn_mech->SetValue(w, c.cn_mech);
      contact_count->SetValue(w, stress.value[quicksand::filters::StressSum::kContacts]);
      grain_count->SetValue(w, coordination.value[quicksand::filters::CoordinationSum::kGrains]);
    }
  });
  quicksand::filters::SetFieldValue(image->GetFieldData(), "window_size", grid.size, 3);
  const double overlap[3] = {grid.Overlap(0), grid.Overlap(1), grid.Overlap(2)};
  quicksand::filters::SetFieldValue(image->GetFieldData(), "window_overlap", overlap, 3);
  return 1;
}

void vtkQuicksandWindowMap::PrintSelf(ostream& os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
  os << indent << "WindowCount: " << this->WindowCount[0] << " " << this->WindowCount[1] << " "
     << this->WindowCount[2] << "\n";
  os << indent << "Overlap: " << this->Overlap << "\n";
  os << indent << "WindowSize: " << this->WindowSize[0] << " " << this->WindowSize[1] << " "
     << this->WindowSize[2] << "\n";
  os << indent << "Bounds:";
  for (double b : this->Bounds) {
    os << " " << b;
  }
  os << "\n";
  for (const auto& [label, name] : {std::pair{"GrainIdArrayName", this->GrainIdArrayName},
                                    {"FirstGrainArrayName", this->FirstGrainArrayName},
                                    {"SecondGrainArrayName", this->SecondGrainArrayName},
                                    {"WallArrayName", this->WallArrayName},
                                    {"ContactPointArrayName", this->ContactPointArrayName},
                                    {"BranchArrayName", this->BranchArrayName},
                                    {"NormalForceArrayName", this->NormalForceArrayName},
                                    {"TangentialForceArrayName", this->TangentialForceArrayName}}) {
    os << indent << label << ": " << quicksand::filters::OrNone(name) << "\n";
  }
}
