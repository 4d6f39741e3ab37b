// The Christoffersen (Love-Weber) effective stress of docs/physics.md section 4 from the contacts
// of a run directory: sigma_ab = (1 / V) sum f_a b_b, f = normal_force + tangential_force (the
// elastic normal and friction force i exerts on j, or the grain on the wall; the viscous force
// is left out), b = branch; symmetrised, compression positive, Pa.
#ifndef quicksandContactStress_h
#define quicksandContactStress_h

#include <array>

#include "vtkType.h"

class vtkAlgorithm;
class vtkDataSet;
class vtkDataArray;

namespace quicksand::filters {
// The contact arrays the stress reads, looked up by name in the contacts' cell data.
struct ContactForces {
  vtkDataArray* contact_point = nullptr;
  vtkDataArray* branch = nullptr;
  vtkDataArray* normal_force = nullptr;
  vtkDataArray* tangential_force = nullptr;
  vtkDataArray* wall = nullptr;

  // False after an error on `filter` naming the missing or mistyped array.
  bool Find(vtkAlgorithm* filter, vtkDataSet* contacts, const char* contact_point_name,
            const char* branch_name, const char* normal_force_name,
            const char* tangential_force_name, const char* wall_name);
  bool IsWall(vtkIdType contact) const;
  void ContactPoint(vtkIdType contact, double x[3]) const;
};

// Partial sums over contacts, one flat array so that a reduction across ranks (MPI) combines
// them in one call: [Moment(a, b)] sum of f_a b_b (row a, column b), [kContacts] the contacts
// counted.
struct StressSum {
  static constexpr int size = 10;
  static constexpr int kContacts = 9;
  static constexpr int Moment(int a, int b) { return 3 * a + b; }
  std::array<double, size> value{};
  StressSum& operator+=(const StressSum& other);
};
// One contact's term f (outer) b.
StressSum ContactTerm(const ContactForces& contacts, vtkIdType contact);

// What is reported from a sum over a volume V (m^3).
struct StressMeasure {
  std::array<double, 9> sigma{};      // symmetric part of the sum over V, row-major, Pa
  std::array<double, 3> principal{};  // its eigenvalues s1 >= s2 >= s3, Pa
  double p = 0.0;                     // (s1 + s2 + s3) / 3 (Eq. 1), Pa
  double q = 0.0;  // sqrt(((s1 - s2)^2 + (s2 - s3)^2 + (s3 - s1)^2) / 2) (Eq. 2), Pa
};
StressMeasure MeasureStress(const StressSum& sum, double volume);
}  // namespace quicksand::filters

#endif
