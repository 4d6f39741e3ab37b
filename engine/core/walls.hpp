// The six rigid walls of the triaxial cell, planes normal to the axes. Wall w sits on axis w / 2,
// on the low side for even w and the high side for odd w: 0 x_min, 1 x_max, ..., 5 z_max.
// A wall is fixed, moved at a prescribed speed, or servo-controlled to a target normal stress.
// Wall-grain contacts use the normal law of docs/physics.md with the grain's mass; walls are frictionless.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "engine/core/grains.hpp"
#include "engine/core/material.hpp"
#include "engine/core/neighbour_list.hpp"

namespace quicksand {

// The walls by index (see the top of this file) and the cell's loading axis: the triaxial
// protocol moves the kZMin and kZMax walls and measures eps_z along kAxialAxis.
inline constexpr int kWalls = 6;
inline constexpr int kXMin = 0, kXMax = 1, kYMin = 2, kYMax = 3, kZMin = 4, kZMax = 5;
inline constexpr int kAxialAxis = 2;

// constant_volume: both walls of the axis move so that the box keeps its reference volume while the
// other walls move (the usual DEM shortcut for an undrained test; Box::hold_volume).
enum class WallControl { fixed, velocity, servo, constant_volume };
std::string to_string(WallControl c);

struct Wall {
  WallControl control = WallControl::fixed;
  double position = 0.0;        // m, coordinate of the plane on its axis
  double inward_speed = 0.0;    // m/s, its speed now; set by the servo for `servo`
  double target_stress = 0.0;   // Pa, compression positive (servo)
  // Results of the last force evaluation:
  // N, normal force the grains (and the force terms: the pore water's boundary layer) exert on the
  // wall, outward positive, and its static part (kn overlap, the water's push), which the servo
  // controls.
  double force = 0.0;
  double elastic_force = 0.0;
  std::int64_t contacts = 0;
  // Velocity control: the speed the wall runs at once its ramp is over, and the ramp's
  // acceleration (m/s^2; 0: no ramp). Settings of the scene, applied on every start.
  double velocity = 0.0;
  double acceleration = 0.0;
};

struct ServoSettings {
  double gain = 0.5;        // alpha in v = alpha A (sigma - target) / (Kn N_contacts dt)
  double max_speed = 0.0;   // m/s cap on the servo's wall speed (set from the grains if 0)
};

// The sample's own response along each axis, for servo walls that hold the sample's stress rather
// than their own (an affine compression: the grains' jamming loads the interior at once, and the
// walls feel it only once the load has reached them): the whole-sample contact stress sigma_aa,
// wall contacts included (Pa), and its stiffness against stretches of the axes carried into the
// sample, the normal springs' affine modulus M_ab = d sigma_aa / d eps_b (Pa).
struct SampleResponse {
  std::array<double, 3> stress{};
  std::array<std::array<double, 3>, 3> modulus{};
};

// The servo walls of each axis and their mean target (Pa), and the mean over the servo axes of the
// sample's stress minus that target: what an affine servo holds (Box::hold_sample_stress).
struct ServoAxes {
  std::array<int, 3> walls{};
  std::array<double, 3> target{};
  int axes = 0;
  double mean_target = 0.0;
  double mean_excess(const SampleResponse& sample) const;
};

// Cyclic axial loading (a cyclic triaxial test) of the walls of kAxialAxis: a sine of `frequency`
// Hz in phase 0 at the step `start_step` (the stage's start), of amplitude `amplitude` about
// `mean`. Stress control: the axial walls are servo walls whose target sigma_z it moves (Pa);
// strain control: velocity walls that follow eps_z (about 0, from the reference length).
struct AxialCycle {
  enum class Control { stress, strain };
  Control control = Control::stress;
  double mean = 0.0;       // Pa (stress control; strain control cycles about eps_z = 0)
  double amplitude = 0.0;  // Pa of sigma_z, or of eps_z
  double frequency = 0.0;  // Hz
  std::int64_t start_step = 0;
  // Cycles since the start at the step, counted from the step number so that a restart computes
  // the same phase to the bit.
  double cycles(std::int64_t step, double dt) const {
    return frequency * (static_cast<double>(step - start_step) * dt);
  }
  double at(double cycles) const;  // the loaded quantity after `cycles`: mean + amplitude sin(2 pi N)
};

// One grain's contact with a wall: its push (N, outward on the wall) and the push's elastic part.
struct WallPush {
  int wall;
  double push, elastic;
};

// Per-wall totals of one force evaluation (summed in fixed blocks).
struct WallSums {
  std::array<double, kWalls> force{}, elastic{};
  std::array<std::int64_t, kWalls> contacts{};
  void add(const WallPush& p) {
    force[p.wall] += p.push;
    elastic[p.wall] += p.elastic;
    ++contacts[p.wall];
  }
  WallSums& operator+=(const WallSums& o) {
    for (int w = 0; w < kWalls; ++w) {
      force[w] += o.force[w];
      elastic[w] += o.elastic[w];
      contacts[w] += o.contacts[w];
    }
    return *this;
  }
};

class Box {
 public:
  static constexpr int kWalls = quicksand::kWalls;
  static int axis(int w) { return w / 2; }
  static double outward(int w) { return (w % 2) ? 1.0 : -1.0; }
  static const char* name(int w);

  std::array<Wall, kWalls> walls;
  ServoSettings servo;
  // Lengths at the start of the run's stage (m): strains are measured from them and a strain-rate
  // wall's speed follows from them; a continued run keeps them.
  std::array<double, 3> reference_length{};
  // The grain centres follow the box's stretch: each step maps every free centre from the walls'
  // old span to their new one, axis by axis about the box's centre, so the compaction acts
  // everywhere at once instead of being driven in from the walls (docs/physics.md section 6). The
  // servo walls then hold the sample's stress (hold_sample_stress), equal to theirs at rest, and a
  // contact's dashpot sees only the motion relative to the stretch. A setting of the scene, like
  // the walls' controls (a checkpoint records it only to say how its forces were made); false
  // in every physical stage.
  bool affine = false;
  // Cyclic axial loading, moved by follow_cycle each step; a setting of the scene, like `affine`.
  std::optional<AxialCycle> cycle;

  static Box around(Vec3 lo, Vec3 hi);
  double length(int a) const { return walls[2 * a + 1].position - walls[2 * a].position; }
  double area(int w) const;
  double volume() const { return length(0) * length(1) * length(2); }
  double stress(int w) const { return walls[w].force / area(w); }
  // Distance from x to wall w's plane, positive inside the box.
  double gap(int w, const Vec3& x) const { return -outward(w) * (x[axis(w)] - walls[w].position); }
  Bounds bounds() const;
  // The approach speed of a grain of velocity v towards wall w, the wall's own motion included
  // (the normal law of a wall contact, docs/physics.md section 1, takes the grain's own mass as
  // m_e: its dashpot is normal_dashpot(factor, kn, inv_mass), material.hpp).
  double approach_speed(int w, const Vec3& v) const {
    return outward(w) * v[axis(w)] + walls[w].inward_speed - (affine ? stretch_speed(axis(w)) : 0.0);
  }
  // The inward speed of either wall of axis a in the stretch alone, (v_low + v_high) / 2: under the
  // affine map the grains' velocities are relative to the stretch, which closes a gap to a wall as
  // a growing radius would, unseen by the dashpot (as between grains).
  double stretch_speed(int a) const { return 0.5 * (walls[2 * a].inward_speed + walls[2 * a + 1].inward_speed); }
  // The velocity the stretch alone gives a point x (m/s): 0 at the box's centre, minus each
  // axis' stretch_speed at its walls. Adding it turns a velocity relative to the stretch into one
  // in the box's frame (Simulation::set_affine).
  Vec3 stretch_velocity(const Vec3& x) const;

  // Adds the wall contact forces of grains [begin, end) to their forces (stiffness kn, each grain's
  // dashpot `dashpot[i]`, Contacts::wall_dashpots), calling then(i) once
  // grain i has them (the integrator's half kick rides along instead of making another pass),
  // and gives each contact to sink.add(WallPush): WallSums, or a TeamBlockSums head (reduce.hpp);
  // record() takes the walls' totals once every grain's are summed in fixed blocks, so both the
  // grains' forces and the totals are independent of the thread count.
  template <class Sink, class Then>
  void add_contact_forces(Grains& g, double kn, std::span<const double> dashpot, std::size_t begin,
                          std::size_t end, Sink& sink, Then&& then) const;
  void record(const WallSums& sums);
  void set_reference() { for (int a = 0; a < 3; ++a) reference_length[a] = length(a); }
  double reference_volume() const { return reference_length[0] * reference_length[1] * reference_length[2]; }
  // Sets the servo walls' speed from their last elastic stress (the dashpot part of a wall force
  // follows the wall's own speed and, fed back, would make the servo ring), or from the sample's
  // when given, moves the velocity walls' speed along their ramp, and then the constant-volume
  // walls' (hold_volume).
  void update_speeds(double kn, double dt, const SampleResponse* sample = nullptr);
  // The constant-volume axes' walls' speeds for the next dt: every such axis stretched by one factor
  // so that the box, after every wall's move over dt, has its reference volume again (a target,
  // not a rate: round-off does not accumulate). Both walls of an axis move alike.
  void hold_volume(double dt);
  // The servo walls' speeds for an affine step: they hold the sample's stress (SampleResponse) at
  // their targets, every servo axis at one strain rate until the mean is near its target, and
  // shift together where an axis' two walls carry different stresses.
  void hold_sample_stress(const SampleResponse& sample, double kn, double dt);
  ServoAxes servo_axes() const;
  // The axial walls' target stress (stress control) or speed (strain control: the box's axial
  // length after the next dt is that of the cycle's strain then) for the state at `step`; before
  // update_speeds, whose servo and velocity walls then follow them.
  void follow_cycle(std::int64_t step, double dt);
  // Moves the walls over dt; returns each wall's inward move (m, 0 for a fixed wall), from which
  // the simulation takes the walls' work for the energy budget.
  std::array<double, kWalls> advance(double dt);
  // Elastic energy of the wall contacts of the grains `grains`, 1/2 kn overlap^2 summed, J; with
  // `ranks`, over every rank's own grains (Simulation::owned).
  double elastic_energy(const Grains& g, const Material& m, GrainRange grains, const Comm* ranks = nullptr) const;
};

template <class Sink, class Then>
void Box::add_contact_forces(Grains& g, double kn, std::span<const double> dashpot, std::size_t begin,
                             std::size_t end, Sink& sink, Then&& then) const {
  // A grain can only reach the nearer wall of each axis (the box is wider than a grain).
  std::array<double, 3> middle{};
  for (int a = 0; a < 3; ++a) middle[a] = 0.5 * (walls[2 * a].position + walls[2 * a + 1].position);
  // The arrays' own pointers: through the vectors the compiler would reload them after each store.
  const Vec3* const position = g.position.data();
  const Vec3* const velocity = g.velocity.data();
  const double* const radius = g.radius.data();
  Vec3* const force = g.force.data();
  for (std::size_t i = begin; i < end; ++i) {
    for (int a = 0; a < 3; ++a) {
      const int w = 2 * a + (position[i][a] > middle[a] ? 1 : 0);
      const double overlap = radius[i] - gap(w, position[i]);
      if (!(overlap > 0.0)) continue;
      const double push = kn * overlap + dashpot[i] * approach_speed(w, velocity[i]);  // on the wall, outward
      force[i][a] -= outward(w) * push;
      sink.add({w, push, kn * overlap});
    }
    then(i);
  }
}

}  // namespace quicksand
