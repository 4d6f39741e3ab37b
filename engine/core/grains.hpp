// Grains as a structure of arrays, indexed by a local index 0..n-1. `id` is the stable global id a
// grain keeps for its life (output and checkpoints are keyed by it); the local order may be a
// spatial sort for cache locality. Fixed grains have inv_mass = inv_inertia = 0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <numbers>
#include <vector>

#include "engine/core/vec3.hpp"

namespace quicksand {

struct Grains {
  std::vector<std::int64_t> id;
  std::vector<Vec3> position;          // m
  std::vector<Vec3> velocity;          // m/s
  std::vector<Vec3> angular_velocity;  // rad/s
  std::vector<Vec3> force;             // N, total force of the last evaluation
  std::vector<Vec3> torque;            // N m
  std::vector<double> radius;          // m
  std::vector<double> inv_mass;        // 1/kg, 0 for a fixed grain
  std::vector<double> inv_inertia;     // 1/(kg m^2), 0 for a fixed grain

  std::size_t size() const { return id.size(); }

  // Appends a sphere of the given density; a fixed grain never moves (walls of grains, tests).
  void add(std::int64_t grain_id, Vec3 x, double r, double density, bool fixed = false) {
    const double mass = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    id.push_back(grain_id);
    position.push_back(x);
    velocity.push_back({});
    angular_velocity.push_back({});
    force.push_back({});
    torque.push_back({});
    radius.push_back(r);
    inv_mass.push_back(fixed ? 0.0 : 1.0 / mass);
    inv_inertia.push_back(fixed ? 0.0 : 1.0 / (0.4 * mass * r * r));
  }

  bool fixed(std::size_t i) const { return inv_mass[i] == 0.0; }

  std::size_t bytes() const {
    return size() * (sizeof(std::int64_t) + 5 * sizeof(Vec3) + 3 * sizeof(double));
  }
};

}  // namespace quicksand
