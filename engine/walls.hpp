// The six rigid walls of the triaxial cell, planes normal to the axes. Wall w sits on axis w / 2,
// on the low side for even w and the high side for odd w: 0 x_min, 1 x_max, ..., 5 z_max.
// A wall is fixed, moved at a prescribed speed, or servo-controlled to a target normal stress.
// Wall-grain contacts use the normal law of PHYSICS.md with the grain's mass; walls are frictionless.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "engine/grains.hpp"
#include "engine/material.hpp"
#include "engine/neighbour_list.hpp"

namespace quicksand {

enum class WallControl { fixed, velocity, servo };
std::string to_string(WallControl c);

struct Wall {
  WallControl control = WallControl::fixed;
  double position = 0.0;        // m, coordinate of the plane on its axis
  double inward_speed = 0.0;    // m/s; prescribed for `velocity`, set by the servo for `servo`
  double target_stress = 0.0;   // Pa, compression positive (servo)
  // Results of the last force evaluation:
  double force = 0.0;           // N, normal force the grains exert on the wall, outward positive
  double elastic_force = 0.0;   // N, its elastic part (kn overlap), which the servo controls
  std::int64_t contacts = 0;
};

struct ServoSettings {
  double gain = 0.5;        // alpha in v = alpha A (sigma - target) / (Kn N_contacts dt)
  double max_speed = 0.0;   // m/s cap on the servo's wall speed (set from the grains if 0)
};

struct WallEnergy {
  double elastic = 0.0;  // J, 1/2 kn overlap^2 over wall contacts
};

class Box {
 public:
  static constexpr int kWalls = 6;
  static int axis(int w) { return w / 2; }
  static double outward(int w) { return (w % 2) ? 1.0 : -1.0; }
  static const char* name(int w);

  std::array<Wall, kWalls> walls;
  ServoSettings servo;

  static Box around(Vec3 lo, Vec3 hi);
  double length(int a) const { return walls[2 * a + 1].position - walls[2 * a].position; }
  double area(int w) const;
  double volume() const { return length(0) * length(1) * length(2); }
  double stress(int w) const { return walls[w].force / area(w); }
  // Distance from x to wall w's plane, positive inside the box.
  double gap(int w, const Vec3& x) const { return -outward(w) * (x[axis(w)] - walls[w].position); }
  Bounds bounds() const;

  // Adds every wall's contact force to the grains' forces and records each wall's force and count.
  void add_contact_forces(Grains& g, const Material& m);
  // Sets the servo walls' speed from their last elastic stress: the dashpot part of a wall force
  // follows the wall's own speed and, fed back, would make the servo ring.
  void update_servo(double kn, double dt);
  // Moves the walls over dt; returns the work they did on the grains (J), for the energy budget.
  double advance(double dt);
  WallEnergy energy(const Grains& g, const Material& m) const;
};

}  // namespace quicksand
