// A hand-made snapshot of five grains in a 2 x 2.5 x 2 m box, with the run directory's arrays
// (docs/run_directory.md), small enough that every measured value is worked out by hand in
// tiny_assembly.cxx's comments and in the tests.
//
//   grain  id  centre              radius  contacts
//   0      10  (0.45, 0.6, 0.6)    0.5     grain 1 (c0), grain 2 (c1), wall x_min (c2)
//   1      11  (1.35, 0.6, 0.6)    0.5     grain 0                -> 1 contact: rattler
//   2      12  (0.45, 1.5, 0.6)    0.5     grain 0, wall x_min (c3)
//   3      13  (1.5, 1.5, 1.5)     0.3     none                   -> rattler
//   4      14  (1.5, 2.0, 0.4)     0.45    wall z_min (c4)        -> rattler
#pragma once

#include "vtkPolyData.h"
#include "vtkSmartPointer.h"

namespace quicksand::test {
struct TinyAssembly {
  vtkSmartPointer<vtkPolyData> grains, contacts;
};
TinyAssembly MakeTinyAssembly();

// The sum of f (outer) b (row = force component) over the contacts listed, hand-computed.
//   c0: f = (2, 0.5, 0),   b = (0.9, 0, 0)    -> xx 1.8,  yx 0.45
//   c1: f = (0, 3, -1),    b = (0, 0.9, 0)    -> yy 2.7,  zy -0.9
//   c2: f = (-1.5, 0, 0),  b = (-0.45, 0, 0)  -> xx 0.675
//   c3: f = (-0.5, 0.2, 0), b = (-0.45, 0, 0) -> xx 0.225, yx -0.09
//   c4: f = (0, 0, -0.8),  b = (0, 0, -0.4)   -> zz 0.32
constexpr double sample_volume = 2.0 * 2.5 * 2.0;  // the box, m^3
// Every contact, walls included: c0 + c1 + c2 + c3 + c4.
constexpr double all_contacts_fb[9] = {2.7, 0.0, 0.0, 0.36, 2.7, 0.0, 0.0, -0.9, 0.32};
// The two grain-grain contacts c0 + c1.
constexpr double grain_contacts_fb[9] = {1.8, 0.0, 0.0, 0.45, 2.7, 0.0, 0.0, -0.9, 0.0};
// c1 alone.
constexpr double c1_fb[9] = {0.0, 0.0, 0.0, 0.0, 2.7, 0.0, 0.0, -0.9, 0.0};

// The box [0, 1.4] x [0, 1.2] x [0, 1.2] holds the contact points of c0, c1 and of the wall
// contact c2 (a sub-volume leaves wall contacts out, as the engine), and the centres of grains
// 0 (2 contacts) and 1 (1 contact, a rattler): cn 1.5; grain 0's one contact with a non-rattler
// (c1) gives cn_mech 1.
constexpr double box_bounds[6] = {0.0, 1.4, 0.0, 1.2, 0.0, 1.2};
constexpr double box_volume = 1.4 * 1.2 * 1.2;
constexpr double box_cn = 1.5, box_cn_mech = 1.0;
// The whole sample: 2 x 2 contacts / 5 grains; only c1 joins two non-rattlers (grains 0, 2).
constexpr double sample_cn = 0.8, sample_cn_mech = 1.0;

// The stress a hand-computed f (outer) b sum gives over V: its symmetric part over V, p the trace
// over 3 and q = sqrt(3 J2), which equals Eq. 2's principal-value form without the eigenvalues
// (the filters go through them).
struct HandStress {
  double sigma[9];
  double p, q;
};
HandStress StressFromSum(const double fb[9], double volume);
}  // namespace quicksand::test
