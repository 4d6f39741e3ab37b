/**
 * @class vtkQuicksandPoreWater
 * @brief The pore water inside a sub-volume: its mean pressure, its volumetric strain, its volume.
 *
 * Input: the pore cells of a Quicksand snapshot (pores.vtu: tetrahedra on the grain centres) with
 * cell data `pore_pressure` (Pa), `volume` and `reference_volume` (m^3, signed).
 * Output: the cells, with cell data `in_region` (1 for a cell whose centroid lies inside), and
 * field data `pore_pressure_mean` (Pa: sum u V / sum V over the cells inside, the mean pressure
 * of the water there), `volumetric_strain` (1 - sum V / sum V0 over them, compression positive,
 * as the series' eps_v_cells), `water_volume` (sum V, m^3) and `cells_in_region`. Inside means an
 * implicit function value <= 0 at the cell's centroid; with no function (or WholeSample on) every
 * cell is inside. The boundary layer of water next to the walls (field data `boundary_layer`) is
 * no cell and is not counted. A region with no cell gives zeros.
 */
#ifndef vtkQuicksandPoreWater_h
#define vtkQuicksandPoreWater_h

#include "QuicksandFiltersModule.h"
#include "vtkPassInputTypeAlgorithm.h"

class vtkImplicitFunction;

class QUICKSANDFILTERS_EXPORT vtkQuicksandPoreWater : public vtkPassInputTypeAlgorithm {
 public:
  static vtkQuicksandPoreWater* New();
  vtkTypeMacro(vtkQuicksandPoreWater, vtkPassInputTypeAlgorithm)
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The sub-volume; nullptr (the default) takes every cell.
  virtual void SetImplicitFunction(vtkImplicitFunction*);
  vtkGetObjectMacro(ImplicitFunction, vtkImplicitFunction);
  ///@}

  ///@{
  /// Take every cell even when an implicit function is set (ParaView keeps one).
  vtkSetMacro(WholeSample, vtkTypeBool);
  vtkGetMacro(WholeSample, vtkTypeBool);
  vtkBooleanMacro(WholeSample, vtkTypeBool);
  ///@}

  ///@{
  /// Names of the cell arrays read (defaults: the run directory's names).
  vtkSetStringMacro(PressureArrayName);
  vtkGetStringMacro(PressureArrayName);
  vtkSetStringMacro(VolumeArrayName);
  vtkGetStringMacro(VolumeArrayName);
  vtkSetStringMacro(ReferenceVolumeArrayName);
  vtkGetStringMacro(ReferenceVolumeArrayName);
  ///@}

  /// Includes the implicit function's modification time.
  vtkMTimeType GetMTime() override;

 protected:
  vtkQuicksandPoreWater();
  ~vtkQuicksandPoreWater() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  /**
   * Combines this process's partial sums over its cells (`count` doubles: sum u V, sum V,
   * sum V0, cells) with the other ranks' by element-wise addition, in place. A serial run has
   * nothing to combine; an MPI subclass overrides this with an all-reduce on its controller.
   */
  virtual void ReducePartialSums(double* sums, int count);

  vtkImplicitFunction* ImplicitFunction = nullptr;
  vtkTypeBool WholeSample = false;
  char* PressureArrayName = nullptr;
  char* VolumeArrayName = nullptr;
  char* ReferenceVolumeArrayName = nullptr;

 private:
  vtkQuicksandPoreWater(const vtkQuicksandPoreWater&) = delete;
  void operator=(const vtkQuicksandPoreWater&) = delete;
};

#endif
