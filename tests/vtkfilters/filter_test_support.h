// Reading a filter's results and its error messages in the tests.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "vtkAlgorithm.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"

namespace quicksand::test {
constexpr double tolerance = 1e-12;

inline double FieldValue(vtkDataObject* data, const char* name, int component = 0) {
  vtkDataArray* array = data->GetFieldData()->GetArray(name);
  EXPECT_NE(array, nullptr) << "no field data array " << name;
  return array ? array->GetComponent(0, component) : 0.0;
}

// Collects the error messages a filter reports instead of printing them.
class ErrorLog : public vtkCommand {
 public:
  static ErrorLog* New() { return new ErrorLog; }
  void Execute(vtkObject*, unsigned long, void* message) override {
    text += static_cast<const char*>(message);
    text += '\n';
  }
  std::string text;
};

// Runs the filter and returns whether it succeeded, its errors in `log`.
inline bool RunFilter(vtkAlgorithm* filter, ErrorLog* log) {
  filter->AddObserver(vtkCommand::ErrorEvent, log);
  filter->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, log);
  return filter->GetExecutive()->Update() != 0;
}
}  // namespace quicksand::test
