/**
 * @class vtkQuicksandStress
 * @brief Christoffersen effective stress, p' and q of the contacts inside a sub-volume.
 *
 * Input: the contacts of a Quicksand snapshot (one cell per contact, cell data `contact_point`,
 * `branch`, `normal_force`, `tangential_force`, `wall`; field data `box_size`).
 * Output: the input, with field data `effective_stress` (9 components, symmetric, row-major,
 * Pa, compression positive), `principal_stress` (s1 >= s2 >= s3, Pa), `p_eff` and `q_eff`
 * (docs/physics.md Eqs. 1-2, Pa), `region_volume` (m^3) and `contacts_in_region`.
 *
 * The definitions are the engine's (engine/core/measure.cpp, contact_stress): sigma = sym(sum f b) / V
 * with f = normal_force + tangential_force (no viscous force).
 * - With an implicit function: the grain-grain contacts whose contact point lies inside
 *   (function value <= 0); V is the volume of a vtkBox or vtkSphere (also under a linear
 *   transform), or the Volume property for any other function (an error if it is not set).
 * - Whole sample (no function, or WholeSample on): every contact, wall contacts included, and
 *   V the box volume, the product of the `box_size` field data.
 */
#ifndef vtkQuicksandStress_h
#define vtkQuicksandStress_h

#include "QuicksandFiltersModule.h"
#include "vtkPassInputTypeAlgorithm.h"

class vtkImplicitFunction;

class QUICKSANDFILTERS_EXPORT vtkQuicksandStress : public vtkPassInputTypeAlgorithm {
 public:
  static vtkQuicksandStress* New();
  vtkTypeMacro(vtkQuicksandStress, vtkPassInputTypeAlgorithm)
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The sub-volume; nullptr (the default) measures the whole sample.
  virtual void SetImplicitFunction(vtkImplicitFunction*);
  vtkGetObjectMacro(ImplicitFunction, vtkImplicitFunction);
  ///@}

  ///@{
  /// Measure the whole sample even when an implicit function is set (ParaView keeps one).
  vtkSetMacro(WholeSample, vtkTypeBool);
  vtkGetMacro(WholeSample, vtkTypeBool);
  vtkBooleanMacro(WholeSample, vtkTypeBool);
  ///@}

  ///@{
  /// The sub-volume's volume (m^3) for implicit functions whose volume is not computed (not a
  /// box or a sphere). Ignored otherwise. Default 0: unset.
  vtkSetMacro(Volume, double);
  vtkGetMacro(Volume, double);
  ///@}

  ///@{
  /// Names of the arrays read (defaults: the run directory's names).
  vtkSetStringMacro(ContactPointArrayName);
  vtkGetStringMacro(ContactPointArrayName);
  vtkSetStringMacro(BranchArrayName);
  vtkGetStringMacro(BranchArrayName);
  vtkSetStringMacro(NormalForceArrayName);
  vtkGetStringMacro(NormalForceArrayName);
  vtkSetStringMacro(TangentialForceArrayName);
  vtkGetStringMacro(TangentialForceArrayName);
  vtkSetStringMacro(WallArrayName);
  vtkGetStringMacro(WallArrayName);
  vtkSetStringMacro(BoxSizeArrayName);
  vtkGetStringMacro(BoxSizeArrayName);
  ///@}

  /// Includes the implicit function's modification time.
  vtkMTimeType GetMTime() override;

 protected:
  vtkQuicksandStress();
  ~vtkQuicksandStress() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  /**
   * Combines this process's partial sums (`count` doubles: the f b sum and the contacts
   * counted) with the other ranks' by element-wise addition, in place. A serial run has
   * nothing to combine; an MPI subclass overrides this with an all-reduce on its controller.
   */
  virtual void ReducePartialSums(double* sums, int count);

  vtkImplicitFunction* ImplicitFunction = nullptr;
  vtkTypeBool WholeSample = false;
  double Volume = 0.0;
  char* ContactPointArrayName = nullptr;
  char* BranchArrayName = nullptr;
  char* NormalForceArrayName = nullptr;
  char* TangentialForceArrayName = nullptr;
  char* WallArrayName = nullptr;
  char* BoxSizeArrayName = nullptr;

 private:
  vtkQuicksandStress(const vtkQuicksandStress&) = delete;
  void operator=(const vtkQuicksandStress&) = delete;
};

#endif
