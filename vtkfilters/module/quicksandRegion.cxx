#include "quicksandRegion.h"

#include <cmath>

#include "vtkBox.h"
#include "vtkImplicitFunction.h"
#include "vtkLinearTransform.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkSphere.h"

namespace quicksand::filters {
bool Region::Contains(const double x[3]) const {
  if (!function) {
    return true;
  }
  double point[3] = {x[0], x[1], x[2]};
  return function->FunctionValue(point) <= 0.0;
}

double EnclosedVolume(vtkImplicitFunction* function) {
  double local = 0.0;
  if (auto* box = vtkBox::SafeDownCast(function)) {
    double b[6];
    box->GetBounds(b);
    local = (b[1] - b[0]) * (b[3] - b[2]) * (b[5] - b[4]);
  } else if (auto* sphere = vtkSphere::SafeDownCast(function)) {
    const double r = sphere->GetRadius();
    local = 4.0 / 3.0 * vtkMath::Pi() * r * r * r;
  } else {
    return 0.0;
  }
  vtkAbstractTransform* transform = function->GetTransform();
  if (!transform) {
    return local;
  }
  // The function is evaluated at T(x): a world volume V maps to |det T| V in the function's
  // own frame. A non-linear transform has no single factor.
  auto* linear = vtkLinearTransform::SafeDownCast(transform);
  if (!linear) {
    return 0.0;
  }
  linear->Update();
  vtkMatrix4x4* m = linear->GetMatrix();
  double a[3][3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      a[r][c] = m->GetElement(r, c);
    }
  }
  const double scale = std::abs(vtkMath::Determinant3x3(a));
  return scale > 0.0 ? local / scale : 0.0;
}
}  // namespace quicksand::filters
