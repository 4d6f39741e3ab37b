#include "engine/core/walls.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/core/reduce.hpp"


namespace quicksand {
namespace {

// Within this fraction of the target mean stress the affine servo also corrects each axis
// (Box::hold_sample_stress).
constexpr double kAxisBand = 0.05;
// The affine servo's shift of the box moves at most this fraction of the speed cap.
constexpr double kShiftCap = 0.01;

}  // namespace

std::string to_string(WallControl c) {
  switch (c) {
    case WallControl::fixed: return "fixed";
    case WallControl::velocity: return "velocity";
    case WallControl::servo: return "servo";
    case WallControl::constant_volume: return "constant_volume";
  }
  return "?";
}

const char* Box::name(int w) {
  static const char* names[kWalls] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};
  return names[w];
}

Box Box::around(Vec3 lo, Vec3 hi) {
  Box b;
  for (int a = 0; a < 3; ++a) {
    b.walls[2 * a].position = lo[a];
    b.walls[2 * a + 1].position = hi[a];
  }
  b.set_reference();
  return b;
}

double Box::area(int w) const {
  const int a = axis(w);
  return length((a + 1) % 3) * length((a + 2) % 3);
}

Vec3 Box::stretch_velocity(const Vec3& x) const {
  Vec3 v;
  for (int a = 0; a < 3; ++a) {
    const double centre = 0.5 * (walls[2 * a].position + walls[2 * a + 1].position);
    v[a] = -2.0 * stretch_speed(a) * (x[a] - centre) / length(a);
  }
  return v;
}

Bounds Box::bounds() const {
  Bounds b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = walls[2 * a].position;
    b.hi[a] = walls[2 * a + 1].position;
  }
  return b;
}

void Box::record(const WallSums& sums) {
  for (int w = 0; w < kWalls; ++w) {
    walls[w].force = sums.force[w];
    walls[w].elastic_force = sums.elastic[w];
    walls[w].contacts = sums.contacts[w];
  }
}

void Box::update_speeds(double kn, double dt, const SampleResponse* sample) {
  for (Wall& wall : walls) {
    if (wall.control != WallControl::velocity) continue;
    // A linear ramp: a wall started at full speed hits the grains at rest with a dashpot spike
    // and sends a stress wave through the sample (docs/physics.md section 5).
    const double step = wall.acceleration > 0.0 ? wall.acceleration * dt : std::abs(wall.velocity - wall.inward_speed);
    wall.inward_speed += std::clamp(wall.velocity - wall.inward_speed, -step, step);
  }
  if (sample) {
    hold_sample_stress(*sample, kn, dt);
  } else {
    for (int w = 0; w < kWalls; ++w) {
      Wall& wall = walls[w];
      if (wall.control != WallControl::servo) continue;
      const double excess = wall.elastic_force / area(w) - wall.target_stress;  // > 0: move out
      const double gain =
          servo.gain * area(w) / (kn * static_cast<double>(std::max<std::int64_t>(wall.contacts, 1)) * dt);
      wall.inward_speed = std::clamp(-gain * excess, -servo.max_speed, servo.max_speed);
    }
  }
  hold_volume(dt);
}

void Box::hold_volume(double dt) {
  double moved = 1.0, held = 1.0;  // the other axes' lengths after dt; the held axes' now
  int axes = 0;
  for (int a = 0; a < 3; ++a) {
    if (walls[2 * a].control == WallControl::constant_volume) {
      held *= length(a);
      ++axes;
      continue;
    }
    double next = length(a);
    for (int w : {2 * a, 2 * a + 1})
      if (walls[w].control != WallControl::fixed) next -= walls[w].inward_speed * dt;
    moved *= next;
  }
  if (axes == 0) return;
  const double stretch = std::pow(reference_volume() / (moved * held), 1.0 / axes);
  for (int a = 0; a < 3; ++a) {
    if (walls[2 * a].control != WallControl::constant_volume) continue;
    const double inward = 0.5 * length(a) * (1.0 - stretch) / dt;
    walls[2 * a].inward_speed = walls[2 * a + 1].inward_speed = inward;
  }
}

double AxialCycle::at(double n) const {
  return mean + amplitude * std::sin(2.0 * std::numbers::pi * n);
}

void Box::follow_cycle(std::int64_t step, double dt) {
  const int low = 2 * kAxialAxis, high = low + 1;
  if (cycle->control == AxialCycle::Control::stress) {
    walls[low].target_stress = walls[high].target_stress = cycle->at(cycle->cycles(step, dt));
    return;
  }
  // A target length, not a rate: the walls' round-off does not accumulate into a drift.
  const double target = reference_length[kAxialAxis] * (1.0 - cycle->at(cycle->cycles(step + 1, dt)));
  const double inward = 0.5 * (length(kAxialAxis) - target) / dt;
  for (Wall* w : {&walls[low], &walls[high]}) {
    w->velocity = w->inward_speed = inward;
    w->acceleration = 0.0;
  }
}

ServoAxes Box::servo_axes() const {
  ServoAxes out;
  for (int w = 0; w < kWalls; ++w)
    if (walls[w].control == WallControl::servo) {
      ++out.walls[axis(w)];
      out.target[axis(w)] += walls[w].target_stress;
    }
  for (int a = 0; a < 3; ++a) {
    if (out.walls[a] == 0) continue;
    out.target[a] /= out.walls[a];
    out.mean_target += out.target[a];
    ++out.axes;
  }
  if (out.axes > 0) out.mean_target /= out.axes;
  return out;
}

double ServoAxes::mean_excess(const SampleResponse& sample) const {
  double sum = 0.0;
  for (int a = 0; a < 3; ++a)
    if (walls[a] > 0) sum += sample.stress[a] - target[a];
  return axes > 0 ? sum / axes : 0.0;
}

void Box::hold_sample_stress(const SampleResponse& sample, double kn, double dt) {
  const ServoAxes servo_of = servo_axes();
  if (servo_of.axes == 0) return;
  const double mean_excess = servo_of.mean_excess(sample);
  // The mean over the servo axes of sigma_aa's response to one strain of all of them.
  double common_modulus = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (servo_of.walls[a] > 0 && servo_of.walls[b] > 0) common_modulus += sample.modulus[a][b] / servo_of.axes;
  // The strain a step that closes gain x the excess at the normal springs' affine modulus (an
  // upper bound of the real stiffness); at the speed caps without contacts. Compression positive.
  // One strain for every axis from their mean: driven axis by axis while the sample is a dense
  // gas (no stiffness, a stress that fluctuates about the target) the servo banged between its
  // caps and a frictionless sample flattened to half its height. Only once the mean is within
  // kAxisBand of the target does each axis also close its own difference from the mean, so that
  // every wall can reach its target. Without contacts a strain of 1 a step, far above any cap,
  // is scaled down to the caps below.
  auto closing = [&](double excess, double modulus) {
    return modulus > 0.0 ? -servo.gain * excess / modulus : excess < 0.0 ? 1.0 : excess > 0.0 ? -1.0 : 0.0;
  };
  const double common = closing(mean_excess, common_modulus);
  const bool per_axis = common_modulus > 0.0 && std::abs(mean_excess) <= kAxisBand * servo_of.mean_target;
  std::array<double, 3> strain{};
  double scale = 1.0;  // the caps scale every axis alike, keeping the proportions of the strains
  for (int a = 0; a < 3; ++a) {
    if (servo_of.walls[a] == 0) continue;
    strain[a] = common;
    if (per_axis && sample.modulus[a][a] > 0.0)
      strain[a] += closing(sample.stress[a] - servo_of.target[a] - mean_excess, sample.modulus[a][a]);
    const double cap = servo.max_speed * dt * servo_of.walls[a] / length(a);
    if (std::abs(strain[a]) > cap) scale = std::min(scale, cap / std::abs(strain[a]));
  }
  for (int w = 0; w < kWalls; ++w)
    if (walls[w].control == WallControl::servo)
      walls[w].inward_speed = scale * strain[axis(w)] * length(axis(w)) / (servo_of.walls[axis(w)] * dt);
  // The box follows the sample: the stretch cannot shift it, so an axis whose two walls carry
  // different stresses moves both walls the same way, away from the harder-pressed one, by the
  // walls method's servo on half the difference, within 1% of the cap (a translation, which the
  // map does not carry). Without it a damped frictionless sample held its two walls 4% apart;
  // faster, the walls shook the outer grains while the dense gas's few wall contacts fluctuated,
  // and compacted a shell as the walls method does (central p' 0.82 of the whole at a quarter cap).
  for (int a = 0; a < 3; ++a) {
    if (servo_of.walls[a] != 2) continue;
    Wall &low = walls[2 * a], &high = walls[2 * a + 1];
    const double half_difference = 0.5 * (low.elastic_force - high.elastic_force) / area(2 * a);
    const double contacts = static_cast<double>(std::max<std::int64_t>(std::max(low.contacts, high.contacts), 1));
    const double room = std::max(0.0, std::min(kShiftCap * servo.max_speed, servo.max_speed - std::abs(low.inward_speed)));
    const double shift = std::clamp(servo.gain * area(2 * a) / (kn * contacts * dt) * half_difference, -room, room);
    low.inward_speed -= shift;
    high.inward_speed += shift;
  }
}

std::array<double, Box::kWalls> Box::advance(double dt) {
  std::array<double, kWalls> moves{};
  for (int w = 0; w < kWalls; ++w) {
    Wall& wall = walls[w];
    if (wall.control == WallControl::fixed) continue;
    moves[w] = wall.inward_speed * dt;
    wall.position -= outward(w) * moves[w];
  }
  return moves;
}

double Box::elastic_energy(const Grains& g, const Material& m, GrainRange grains, const Comm* ranks) const {
  return deterministic_sum<double>(grains, kThreadedFrom, ranks, [&](std::size_t i) {
    double s = 0.0;
    for (int w = 0; w < kWalls; ++w) {
      const double overlap = g.radius[i] - gap(w, g.position[i]);
      if (overlap > 0.0) s += 0.5 * m.kn * overlap * overlap;
    }
    return s;
  });
}

}  // namespace quicksand
