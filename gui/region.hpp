// A sub-volume of the sample, a box or a sphere, and what the plugin's filters measure inside it
// (the viewer's region panel): every number comes from vtkQuicksandStress,
// vtkQuicksandCoordination and vtkQuicksandPoreWater, so the panel shows what ParaView with the
// plugin would.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "render/run_reader.hpp"

class vtkImplicitFunction;
template <class T>
class vtkSmartPointer;

namespace quicksand::gui {

struct Region {
  enum class Shape { box, sphere };
  Shape shape = Shape::box;
  std::array<double, 3> lo{}, hi{};  // m: the box's corners
  std::array<double, 3> centre{};    // m: the sphere's
  double radius = 0.0;               // m
  bool operator==(const Region&) const = default;

  static Region box(std::array<double, 3> lo, std::array<double, 3> hi);
  static Region sphere(std::array<double, 3> centre, double radius);
  // The box, or the box about the sphere.
  std::array<double, 6> bounds() const;
  // vtkBox or vtkSphere: the implicit function the filters take.
  vtkSmartPointer<vtkImplicitFunction> function() const;
};

// A region of `fraction` of the sample's size about its centre (the panel's first region): the
// box of that fraction of each side, or the sphere of that fraction of half the shortest side.
Region central_region(const render::SnapshotData& snapshot, Region::Shape shape, double fraction);

struct RegionMeasures {
  std::array<double, 9> stress{};  // Christoffersen effective stress, row-major, Pa
  double p_eff = 0.0, q_eff = 0.0;  // Pa
  double cn = 0.0, cn_mech = 0.0;
  double grains = 0.0, contacts = 0.0;  // inside the region
  // The pore water of the cells whose centroid is inside (vtkQuicksandPoreWater); unset when dry.
  struct Water {
    double pore_pressure = 0.0;      // Pa, sum u V / sum V
    double volumetric_strain = 0.0;  // 1 - sum V / sum V0
    double volume = 0.0;             // m^3
    double cells = 0.0;
  };
  std::optional<Water> water;
};

// Throws RunReadError naming the file when a snapshot lacks an array the filters read.
RegionMeasures measure_region(const render::SnapshotData& snapshot, const Region& region);
// The same filters over the whole sample (their WholeSample setting).
RegionMeasures measure_sample(const render::SnapshotData& snapshot);

}  // namespace quicksand::gui
