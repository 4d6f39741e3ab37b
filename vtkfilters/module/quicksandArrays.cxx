#include "quicksandArrays.h"

#include "vtkAlgorithm.h"
#include "vtkCompositeDataIterator.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataArray.h"
#include "vtkDataSet.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkSmartPointer.h"

namespace quicksand::filters {
vtkDataArray* RequireArray(vtkAlgorithm* filter, vtkFieldData* data, const char* where,
                           const char* name, int components, vtkIdType tuples) {
  if (!name || !*name) {
    vtkErrorWithObjectMacro(filter, "No array name set for an array of the " << where << ".");
    return nullptr;
  }
  vtkAbstractArray* found = data ? data->GetAbstractArray(name) : nullptr;
  if (!found) {
    vtkErrorWithObjectMacro(filter, "The " << where << " has no array '" << name << "'.");
    return nullptr;
  }
  auto* numeric = vtkDataArray::SafeDownCast(found);
  if (!numeric || numeric->GetNumberOfComponents() != components) {
    vtkErrorWithObjectMacro(
        filter, "Array '" << name << "' of the " << where << " is a " << found->GetClassName()
                          << " with " << found->GetNumberOfComponents()
                          << " components; expected a numeric array with " << components << ".");
    return nullptr;
  }
  if (numeric->GetNumberOfTuples() < tuples) {
    vtkErrorWithObjectMacro(filter, "Array '" << name << "' of the " << where << " has "
                                              << numeric->GetNumberOfTuples()
                                              << " tuples; expected " << tuples << ".");
    return nullptr;
  }
  return numeric;
}

vtkDataSet* SingleDataSet(vtkAlgorithm* filter, vtkDataObject* data, const char* what) {
  if (auto* dataset = vtkDataSet::SafeDownCast(data)) {
    return dataset;
  }
  auto* composite = vtkCompositeDataSet::SafeDownCast(data);
  vtkDataSet* leaf = nullptr;
  int leaves = 0;
  if (composite) {
    auto it = vtkSmartPointer<vtkCompositeDataIterator>::Take(composite->NewIterator());
    for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem()) {
      if (auto* dataset = vtkDataSet::SafeDownCast(it->GetCurrentDataObject())) {
        leaf = dataset;
        ++leaves;
      }
    }
  }
  if (leaves != 1) {
    vtkErrorWithObjectMacro(filter, "The " << what << " input must be one dataset (Extract Block "
                                           << "of the snapshot's block); got "
                                           << (data ? data->GetClassName() : "nothing") << " with "
                                           << leaves << " datasets.");
    return nullptr;
  }
  return leaf;
}

void SetFieldValue(vtkFieldData* data, const char* name, const double* values, int components) {
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->InsertNextTuple(values);
  data->AddArray(array);
}
}  // namespace quicksand::filters
