// A box-shaped sub-volume of the sample and what the plugin's filters measure inside it (the
// viewer's region panel): every number comes from vtkQuicksandStress and vtkQuicksandCoordination,
// so the panel shows what ParaView with the plugin would.
#pragma once

#include <array>

#include "render/run_reader.hpp"

namespace quicksand::gui {

struct RegionBox {
  std::array<double, 3> lo{}, hi{};  // m
  bool operator==(const RegionBox&) const = default;
};

// The box of `fraction` of the sample's box size about its centre (the panel's first region).
RegionBox central_box(const render::SnapshotData& snapshot, double fraction);

struct RegionMeasures {
  std::array<double, 9> stress{};  // Christoffersen effective stress, row-major, Pa
  double p_eff = 0.0, q_eff = 0.0;  // Pa
  double cn = 0.0, cn_mech = 0.0;
  double grains = 0.0, contacts = 0.0;  // inside the box
};

// Throws RunReadError naming the file when a snapshot lacks an array the filters read.
RegionMeasures measure_region(const render::SnapshotData& snapshot, const RegionBox& box);

}  // namespace quicksand::gui
