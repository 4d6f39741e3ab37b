/**
 * @class vtkQuicksandCoordination
 * @brief Contacts per grain and the coordination numbers of the grains inside a sub-volume.
 *
 * Input 0: the grains of a Quicksand snapshot (points, point data `id`). Input 1 (the
 * contacts connection): the contacts, one cell per contact, cell data `id_i`, `id_j` (the two
 * grains' ids, id_j = -1 for a wall contact) and `wall` (-1 between two grains, else the wall's
 * index).
 * Output: the grains, with point data `contact_count` (grain-grain contacts), `wall_contact_count`,
 * `rattler` (1 for fewer than 2 contacts, wall contacts counted) and `in_region` (1 for a grain
 * whose centre lies inside), and field data `cn`, `cn_mech`, `grains_in_region`,
 * `rattlers_in_region`.
 *
 * The definitions are the engine's (engine/core/measure.cpp, coordination): over the grains inside,
 * cn is the mean number of grain-grain contacts (2 contacts / grains for the whole sample), and
 * cn_mech leaves out the rattlers, found in one pass over the whole input, and counts only
 * contacts between two non-rattlers. Inside means an implicit function value <= 0; with no
 * function (or WholeSample on) every grain is inside.
 */
#ifndef vtkQuicksandCoordination_h
#define vtkQuicksandCoordination_h

#include "QuicksandFiltersModule.h"
#include "vtkPassInputTypeAlgorithm.h"

class vtkImplicitFunction;

class QUICKSANDFILTERS_EXPORT vtkQuicksandCoordination : public vtkPassInputTypeAlgorithm {
 public:
  static vtkQuicksandCoordination* New();
  vtkTypeMacro(vtkQuicksandCoordination, vtkPassInputTypeAlgorithm)
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// The contacts (input port 1).
  void SetContactsConnection(vtkAlgorithmOutput* output);
  void SetContactsData(vtkDataObject* contacts);

  ///@{
  /// The sub-volume; nullptr (the default) counts every grain.
  virtual void SetImplicitFunction(vtkImplicitFunction*);
  vtkGetObjectMacro(ImplicitFunction, vtkImplicitFunction);
  ///@}

  ///@{
  /// Count every grain even when an implicit function is set (ParaView keeps one).
  vtkSetMacro(WholeSample, vtkTypeBool);
  vtkGetMacro(WholeSample, vtkTypeBool);
  vtkBooleanMacro(WholeSample, vtkTypeBool);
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
  ///@}

  /// Includes the implicit function's modification time.
  vtkMTimeType GetMTime() override;

 protected:
  vtkQuicksandCoordination();
  ~vtkQuicksandCoordination() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  /**
   * Combines this process's partial sums over its grains (`count` doubles: contacts, grains,
   * mechanical contacts, non-rattlers, rattlers) with the other ranks' by element-wise
   * addition, in place. A serial run has nothing to combine; an MPI subclass overrides this
   * with an all-reduce on its controller.
   */
  virtual void ReducePartialSums(double* sums, int count);

  vtkImplicitFunction* ImplicitFunction = nullptr;
  vtkTypeBool WholeSample = false;
  char* GrainIdArrayName = nullptr;
  char* FirstGrainArrayName = nullptr;
  char* SecondGrainArrayName = nullptr;
  char* WallArrayName = nullptr;

 private:
  vtkQuicksandCoordination(const vtkQuicksandCoordination&) = delete;
  void operator=(const vtkQuicksandCoordination&) = delete;
};

#endif
