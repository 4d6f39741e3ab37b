/**
 * @class vtkQuicksandWindowMap
 * @brief p', q, the effective stress and the coordination numbers on a regular grid of
 * sub-volumes (windows).
 *
 * Inputs as vtkQuicksandCoordination: port 0 the grains, port 1 (the contacts connection) the
 * contacts with the arrays of both vtkQuicksandStress and vtkQuicksandCoordination.
 * Output: vtkImageData with one cell per window, cell data `effective_stress` (9 components,
 * Pa), `principal_stress`, `p_eff`, `q_eff` (Pa), `cn`, `cn_mech`, `contacts` (grain-grain
 * contacts whose contact point lies in the window) and `grains` (grains whose centre lies in it);
 * field data `window_size` (m) and `window_overlap` (per axis, the fraction of a window shared
 * with its neighbour).
 *
 * Each window is a box measured exactly as vtkQuicksandStress and vtkQuicksandCoordination
 * measure a vtkBox: grain-grain contacts only, V the window's volume. WindowCount windows per
 * axis span Bounds (default: the bounds of the grain centres), the first starting at its low
 * end and the last ending at its high end. Their size is either WindowSize, where set, or what
 * makes neighbours share the fraction Overlap of a window: L / (N - (N - 1) Overlap). The image's
 * cells are centred on the windows and spaced by their stride: with overlap a window reaches
 * half the overlap beyond its cell on each side.
 */
#ifndef vtkQuicksandWindowMap_h
#define vtkQuicksandWindowMap_h

#include "QuicksandFiltersModule.h"
#include "vtkImageAlgorithm.h"

class QUICKSANDFILTERS_EXPORT vtkQuicksandWindowMap : public vtkImageAlgorithm {
 public:
  static vtkQuicksandWindowMap* New();
  vtkTypeMacro(vtkQuicksandWindowMap, vtkImageAlgorithm)
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// The contacts (input port 1).
  void SetContactsConnection(vtkAlgorithmOutput* output);
  void SetContactsData(vtkDataObject* contacts);

  ///@{
  /// Windows along x, y and z (at least 1 each; default 4 4 4).
  vtkSetVector3Macro(WindowCount, int);
  vtkGetVector3Macro(WindowCount, int);
  ///@}

  ///@{
  /// Fraction of a window shared with its neighbour, in [0, 0.95] (default 0), along the axes
  /// whose WindowSize is not set.
  vtkSetClampMacro(Overlap, double, 0.0, 0.95);
  vtkGetMacro(Overlap, double);
  ///@}

  ///@{
  /// Window size along x, y, z (m); 0 (the default) along an axis takes it from Overlap. Below
  /// the length of Bounds along that axis (at most, for one window); smaller than L / N leaves
  /// gaps between the windows.
  vtkSetVector3Macro(WindowSize, double);
  vtkGetVector3Macro(WindowSize, double);
  ///@}

  ///@{
  /// The region the windows cover, xmin xmax ymin ymax zmin zmax (m). An empty box (the
  /// default) means the bounds of the grain centres.
  vtkSetVector6Macro(Bounds, double);
  vtkGetVector6Macro(Bounds, double);
  ///@}

  ///@{
  /// Names of the arrays read (defaults: the run directory's names).
  vtkSetStringMacro(GrainIdArrayName);
  vtkGetStringMacro(GrainIdArrayName);
  vtkSetStringMacro(FirstGrainArrayName);
  vtkGetStringMacro(FirstGrainArrayName);
  vtkSetStringMacro(SecondGrainArrayName);
  vtkGetStringMacro(SecondGrainArrayName);
  vtkSetStringMacro(WallArrayName);
  vtkGetStringMacro(WallArrayName);
  vtkSetStringMacro(ContactPointArrayName);
  vtkGetStringMacro(ContactPointArrayName);
  vtkSetStringMacro(BranchArrayName);
  vtkGetStringMacro(BranchArrayName);
  vtkSetStringMacro(NormalForceArrayName);
  vtkGetStringMacro(NormalForceArrayName);
  vtkSetStringMacro(TangentialForceArrayName);
  vtkGetStringMacro(TangentialForceArrayName);
  ///@}

 protected:
  vtkQuicksandWindowMap();
  ~vtkQuicksandWindowMap() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  /**
   * Combines this process's partial sums (`count` doubles: for each window in cell order the
   * f b sum, the contacts, and the coordination sums) with the other ranks' by element-wise
   * addition, in place. A serial run has nothing to combine; an MPI subclass overrides this
   * with one all-reduce on its controller.
   */
  virtual void ReducePartialSums(double* sums, vtkIdType count);

  int WindowCount[3] = {4, 4, 4};
  double Overlap = 0.0;
  double WindowSize[3] = {0.0, 0.0, 0.0};
  double Bounds[6] = {0.0, -1.0, 0.0, -1.0, 0.0, -1.0};
  char* GrainIdArrayName = nullptr;
  char* FirstGrainArrayName = nullptr;
  char* SecondGrainArrayName = nullptr;
  char* WallArrayName = nullptr;
  char* ContactPointArrayName = nullptr;
  char* BranchArrayName = nullptr;
  char* NormalForceArrayName = nullptr;
  char* TangentialForceArrayName = nullptr;

 private:
  vtkQuicksandWindowMap(const vtkQuicksandWindowMap&) = delete;
  void operator=(const vtkQuicksandWindowMap&) = delete;
};

#endif
