// The sub-volume a measurement covers: the inside of an implicit function (value <= 0, as
// vtkExtractGeometry and ParaView's Clip read it) or, with no function, the whole sample.
#ifndef quicksandRegion_h
#define quicksandRegion_h

class vtkImplicitFunction;

namespace quicksand::filters {
struct Region {
  vtkImplicitFunction* function = nullptr;  // nullptr: everything is inside

  bool Contains(const double x[3]) const;
  bool IsWholeSample() const { return function == nullptr; }
};

// The volume (m^3) the function encloses where the function alone tells it: a vtkBox or a
// vtkSphere, also under a linear transform (ParaView's Box is one: a box placed, turned and
// scaled by its transform). 0 for anything else (a plane, a cylinder: unbounded, or a shape
// whose volume only the user knows).
double EnclosedVolume(vtkImplicitFunction* function);
}  // namespace quicksand::filters

#endif
