// Contacts per grain and the coordination numbers of docs/physics.md section 4, as the engine
// defines them (engine/core/measure.cpp: contact_counts, coordination): Cn = 2 (grain-grain
// contacts) / grains; rattlers are the grains with fewer than 2 contacts, wall contacts
// counted, left out in one pass; the mechanical Cn is 2 (grain-grain contacts among the rest)
// / (the rest). Over a sub-volume both become means over the grains whose centre lies inside.
#ifndef quicksandContactCounts_h
#define quicksandContactCounts_h

#include <array>
#include <vector>

#include "vtkType.h"

class vtkAlgorithm;
class vtkDataArray;
class vtkDataSet;

namespace quicksand::filters {
// The contact arrays naming the two grains of each contact and whether it is a wall contact.
struct ContactIds {
  vtkDataArray* id_i = nullptr;
  vtkDataArray* id_j = nullptr;  // -1 for a wall contact
  vtkDataArray* wall = nullptr;

  // False after an error on `filter` naming the missing or mistyped array.
  bool Find(vtkAlgorithm* filter, vtkDataSet* contacts, const char* id_i_name,
            const char* id_j_name, const char* wall_name);
};

// Contacts per grain, indexed like the grains' points.
struct GrainContacts {
  std::vector<int> grains;      // grain-grain contacts
  std::vector<int> walls;       // wall contacts
  std::vector<int> mechanical;  // grain-grain contacts between two non-rattlers
  std::vector<unsigned char> rattler;
};
// False after an error on `filter`: a grain id appears twice, or a contact names a grain that
// is not among the grains.
bool CountContacts(vtkAlgorithm* filter, vtkDataArray* grain_ids, const ContactIds& contacts,
                   GrainContacts& out);

// Partial sums over grains, one flat array for a reduction across ranks.
struct CoordinationSum {
  static constexpr int size = 5;
  static constexpr int kGrainContacts = 0;       // grain-grain contacts of the grains summed
  static constexpr int kGrains = 1;
  static constexpr int kMechanicalContacts = 2;  // grain-grain contacts among the non-rattlers
  static constexpr int kNonRattlers = 3;
  static constexpr int kRattlers = 4;
  std::array<double, size> value{};
  CoordinationSum& operator+=(const CoordinationSum& other);
};
CoordinationSum GrainTerm(const GrainContacts& counts, vtkIdType grain);

struct CoordinationMeasure {
  double cn = 0.0;       // 0 when no grain is counted, as the engine
  double cn_mech = 0.0;  // 0 when every grain counted is a rattler
};
CoordinationMeasure MeasureCoordination(const CoordinationSum& sum);
}  // namespace quicksand::filters

#endif
