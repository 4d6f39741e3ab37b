// The named arrays a filter reads and writes. Array names are the run directory's public interface
// (docs/run_directory.md), so a missing or mistyped one is reported with its name and where it
// was looked for: the user can fix a name, not a crash.
#ifndef quicksandArrays_h
#define quicksandArrays_h

#include "vtkType.h"

class vtkAlgorithm;
class vtkDataArray;
class vtkDataObject;
class vtkDataSet;
class vtkFieldData;

namespace quicksand::filters {
// The numeric array `name` in `data` with `components` components and at least `tuples`
// tuples, or nullptr after a vtkErrorMacro on `filter` naming the array and `where`
// ("contacts cell data", ...).
vtkDataArray* RequireArray(vtkAlgorithm* filter, vtkFieldData* data, const char* where,
                           const char* name, int components, vtkIdType tuples);

// The one dataset in `data`: itself, or the single leaf of a composite dataset (what ParaView's
// Extract Block makes of a snapshot's contacts block). nullptr after an error on `filter` naming
// `what` when there is none or more than one.
vtkDataSet* SingleDataSet(vtkAlgorithm* filter, vtkDataObject* data, const char* what);

// Adds (or replaces) a one-tuple array `name` of `components` doubles to `data`: the filters
// report their sums over a region as field data.
void SetFieldValue(vtkFieldData* data, const char* name, const double* values, int components);

// For printing an array name that may be unset.
inline const char* OrNone(const char* name) { return name ? name : "(none)"; }

// The grain-grain/wall flag of a contact: the run directory's `wall` is -1 between two grains
// and the wall's index 0-5 otherwise.
inline bool IsWallContact(double wall) { return wall >= 0.0; }
}  // namespace quicksand::filters

#endif
