#include "quicksandContactStress.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "quicksandArrays.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataSet.h"
#include "vtkMath.h"

namespace quicksand::filters {
bool ContactForces::Find(vtkAlgorithm* filter, vtkDataSet* contacts, const char* contact_point_name,
                         const char* branch_name, const char* normal_force_name,
                         const char* tangential_force_name, const char* wall_name) {
  vtkCellData* data = contacts->GetCellData();
  const vtkIdType n = contacts->GetNumberOfCells();
  const char* where = "contacts cell data";
  contact_point = RequireArray(filter, data, where, contact_point_name, 3, n);
  branch = RequireArray(filter, data, where, branch_name, 3, n);
  normal_force = RequireArray(filter, data, where, normal_force_name, 3, n);
  tangential_force = RequireArray(filter, data, where, tangential_force_name, 3, n);
  wall = RequireArray(filter, data, where, wall_name, 1, n);
  return contact_point && branch && normal_force && tangential_force && wall;
}

bool ContactForces::IsWall(vtkIdType contact) const {
  return IsWallContact(wall->GetComponent(contact, 0));
}

void ContactForces::ContactPoint(vtkIdType contact, double x[3]) const {
  contact_point->GetTuple(contact, x);
}

StressSum& StressSum::operator+=(const StressSum& other) {
  std::transform(value.begin(), value.end(), other.value.begin(), value.begin(), std::plus<>());
  return *this;
}

StressSum ContactTerm(const ContactForces& contacts, vtkIdType contact) {
  double f[3], tangential[3], b[3];
  contacts.normal_force->GetTuple(contact, f);
  contacts.tangential_force->GetTuple(contact, tangential);
  contacts.branch->GetTuple(contact, b);
  StressSum term;
  for (int a = 0; a < 3; ++a) {
    for (int c = 0; c < 3; ++c) {
      term.value[StressSum::Moment(a, c)] = (f[a] + tangential[a]) * b[c];
    }
  }
  term.value[StressSum::kContacts] = 1.0;
  return term;
}

StressMeasure MeasureStress(const StressSum& sum, double volume) {
  StressMeasure m;
  double sigma[3][3];
  for (int a = 0; a < 3; ++a) {
    for (int c = 0; c < 3; ++c) {
      sigma[a][c] = 0.5 * (sum.value[StressSum::Moment(a, c)] + sum.value[StressSum::Moment(c, a)]) / volume;
      m.sigma[3 * a + c] = sigma[a][c];
    }
  }
  double eigenvalues[3], eigenvectors[3][3];
  vtkMath::Diagonalize3x3(sigma, eigenvalues, eigenvectors);
  std::sort(eigenvalues, eigenvalues + 3, std::greater<>());
  const double s1 = eigenvalues[0], s2 = eigenvalues[1], s3 = eigenvalues[2];
  m.principal = {s1, s2, s3};
  m.p = (s1 + s2 + s3) / 3.0;
  m.q = std::sqrt(0.5 * ((s1 - s2) * (s1 - s2) + (s2 - s3) * (s2 - s3) + (s3 - s1) * (s3 - s1)));
  return m;
}
}  // namespace quicksand::filters
