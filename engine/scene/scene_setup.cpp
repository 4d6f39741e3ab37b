#include "engine/scene/scene_setup.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/core/format.hpp"
#include "engine/scene/generator.hpp"
#include "engine/core/neighbour_list.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/scene/resources.hpp"

namespace quicksand {
namespace {

std::vector<PackedGrain> scene_grains(const Scene& scene, Rng& rng, Vec3& lo, Vec3& hi) {
  const GrainSource& src = scene.grains;
  if (src.kind != GrainSource::Kind::generate) {
    lo = *scene.box_min;
    hi = *scene.box_max;
    return src.listed;
  }
  const std::vector<double> radii = src.grading ? draw_radii(src.count, *src.grading, rng)
                                                : draw_radii(src.count, src.radius_min, src.radius_max, rng);
  double solid = 0.0;
  for (double r : radii) solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  if (scene.box_min) {
    lo = *scene.box_min;
    hi = *scene.box_max;
  } else {
    const double side = std::cbrt(solid / src.solid_fraction);
    if (!std::isfinite(side))  // a denormal fraction: the cube would be infinite
      throw SceneError(scene.path + ": key 'grains.solid_fraction': " + digits(src.solid_fraction, 6) +
                       " needs a box of side " + digits(side, 6) + " m for these grains; expected a "
                       "fraction that gives a finite box (a loose cloud is 0.2-0.4)");
    lo = {};
    hi = {side, side, side};
  }
  const double fraction = solid / ((hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z));
  // (A box made from solid_fraction gives it back within rounding.)
  if (fraction > kMaxCloudFraction * (1.0 + 1e-9))
    throw SceneError(scene.path + ": key 'box': too small for " + std::to_string(src.count) +
                     " generated grains: their solid fraction would be " + digits(fraction, 6) +
                     ", expected at most 0.45 for a random cloud");
  try {
    return place_at_random(radii, lo, hi, rng);
  } catch (const std::runtime_error& e) {
    throw SceneError(scene.path + ": key 'grains': " + e.what() +
                     "; expected a looser cloud (lower solid_fraction or a bigger box)");
  }
}

void check_fit(const Scene& scene, const std::vector<PackedGrain>& grains, Vec3 lo, Vec3 hi) {
  const double tol = scene.grains.max_initial_overlap;
  for (std::size_t k = 0; k < grains.size(); ++k)
    for (int a = 0; a < 3; ++a) {
      const double x = grains[k].position[a], r = grains[k].radius;
      if (x - lo[a] < r * (1.0 - tol) || hi[a] - x < r * (1.0 - tol))
        throw SceneError(scene.path + ": key 'box': too small for the grains: grain " +
                         std::to_string(k) + " (centre " + "xyz"[a] + " = " + digits(x, 6) +
                         " m, radius " + digits(r, 6) + " m) crosses the wall at " +
                         digits(x - lo[a] < hi[a] - x ? lo[a] : hi[a], 6) +
                         " m; expected every grain inside the box");
    }
}

void check_overlaps(const Scene& scene, const std::vector<PackedGrain>& grains, Vec3 lo, Vec3 hi) {
  std::vector<Vec3> x(grains.size());
  std::vector<double> r(grains.size());
  for (std::size_t k = 0; k < grains.size(); ++k) {
    x[k] = grains[k].position;
    r[k] = grains[k].radius;
  }
  NeighbourList list;
  list.build(x, r, {lo, hi}, 0.0, kThreadedFrom);
  const double tol = scene.grains.max_initial_overlap;
  for (std::size_t p = 0; p < list.size(); ++p) {
    const auto i = list.first()[p], j = list.second()[p];
    const double overlap = r[i] + r[j] - norm(x[j] - x[i]);
    if (overlap > tol * std::min(r[i], r[j]))
      throw SceneError(scene.path + ": key 'grains." +
                       (scene.grains.kind == GrainSource::Kind::file ? "file" : "list") +
                       "': grains " + std::to_string(i) + " and " + std::to_string(j) +
                       " overlap by " + digits(overlap, 6) + " m; expected at most max_initial_overlap = " +
                       digits(tol, 6) + " of the smaller radius");
  }
}

struct GrainScale {
  double r_mean = 0.0;   // m, by number
  double density = 0.0;  // kg/m^3, of the first free grain (a scene has one density)
};

GrainScale grain_scale(const Grains& g) {
  GrainScale out;
  double r_sum = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    r_sum += g.radius[i];
    if (!g.fixed(i) && out.density == 0.0) {
      const double r = g.radius[i];
      out.density = 1.0 / (g.inv_mass[i] * 4.0 / 3.0 * std::numbers::pi * r * r * r);
    }
  }
  out.r_mean = r_sum / static_cast<double>(g.size());
  return out;
}

// The stress the sample is held at: the largest servo target, or a constant-volume shear's
// confining stress at its start (the target its walls carry, which they do not hold).
double largest_servo_target(const Box& box) {
  double target = 0.0;
  for (const Wall& w : box.walls)
    if (w.control == WallControl::servo || w.control == WallControl::constant_volume)
      target = std::max(target, w.target_stress);
  return target;
}

// The strain rate of inertial number I = rate R sqrt(rho / p0) (docs/physics.md section 5, R the mean
// radius), 0 where the box has no stress to scale with.
double inertial_strain_rate(const Simulation& s, double inertial_number) {
  const GrainScale scale = grain_scale(s.grains);
  const double p0 = largest_servo_target(s.box);
  if (p0 <= 0.0 || scale.density <= 0.0) return 0.0;
  return inertial_number / (scale.r_mean * std::sqrt(scale.density / p0));
}

// The servo's speed cap: that of the strain rate at inertial number kServoInertialNumber over the
// half-box. Faster walls hit the grains hard enough to make them ring; slower ones take long to
// close a loose cloud.
constexpr double kServoInertialNumber = 5e-3;

double default_servo_speed(const Simulation& s) {
  const double half = 0.5 * std::min({s.box.length(0), s.box.length(1), s.box.length(2)});
  const double rate = inertial_strain_rate(s, kServoInertialNumber);
  if (rate <= 0.0) return 1e-4 * grain_scale(s.grains).r_mean / s.dt;
  return rate * half;
}

// A velocity wall's full speed and ramp from its spec: a strain rate (given, or from the inertial
// number) shared by the walls of its axis, over the stage's reference length.
void set_wall_velocity(const Scene& scene, int w, Simulation& s) {
  const WallSpec& spec = scene.walls[w];
  Wall& wall = s.box.walls[w];
  double rate = spec.strain_rate;
  if (spec.inertial_number > 0.0) {
    rate = inertial_strain_rate(s, spec.inertial_number);
    if (rate <= 0.0)
      throw SceneError(scene.path + ": wall " + Box::name(w) + ": 'inertial_number' needs a servo " +
                       "wall's target stress as p0 (I = rate R sqrt(rho / p0)): expected a servo wall");
  }
  if (rate == 0.0) {
    wall.velocity = spec.inward_speed;
    wall.acceleration = 0.0;
    return;
  }
  const int a = Box::axis(w);
  const int moving = (scene.walls[2 * a].control == WallControl::velocity) +
                     (scene.walls[2 * a + 1].control == WallControl::velocity);
  wall.velocity = rate * s.box.reference_length[a] / moving;
  // A linear ramp covers ramp_strain in 2 ramp_strain / rate seconds.
  wall.acceleration = spec.ramp_strain > 0.0 ? wall.velocity * rate / (2.0 * spec.ramp_strain) : 0.0;
}

}  // namespace

void build_state(const Scene& scene, Rng& rng, Simulation& s) {
  check_memory(scene);  // before the grains are drawn
  Vec3 lo, hi;
  const std::vector<PackedGrain> grains = scene_grains(scene, rng, lo, hi);
  check_fit(scene, grains, lo, hi);
  if (scene.grains.kind != GrainSource::Kind::generate) check_overlaps(scene, grains, lo, hi);
  std::vector<bool> fixed(grains.size(), false);
  for (std::int64_t k : scene.grains.fixed) fixed[k] = true;
  s.grains = Grains{};
  for (std::size_t k = 0; k < grains.size(); ++k)
    s.grains.add(static_cast<std::int64_t>(k), grains[k].position, grains[k].radius,
                 scene.grains.density, fixed[k]);
  s.box = Box::around(lo, hi);
}

void apply_settings(const Scene& scene, Simulation& s) {
  s.material = scene.material;
  s.set_affine(scene.affine);  // at the stored walls' speeds, which the velocities are relative to
  for (int w = 0; w < Box::kWalls; ++w) {
    Wall& wall = s.box.walls[w];
    wall.control = scene.walls[w].control;
    wall.target_stress = scene.walls[w].stress;
    // A servo wall keeps the speed it has (a continued run goes on where it was); a velocity wall
    // with a ramp starts from it too.
    if (wall.control == WallControl::fixed) wall.inward_speed = 0.0;
  }
  for (int w = 0; w < Box::kWalls; ++w) {
    Wall& wall = s.box.walls[w];
    if (wall.control != WallControl::velocity) continue;
    set_wall_velocity(scene, w, s);
    if (wall.acceleration == 0.0) wall.inward_speed = wall.velocity;
  }
  const double r_min = *std::min_element(s.grains.radius.begin(), s.grains.radius.end());
  s.skin = scene.skin > 0.0 ? scene.skin : 0.1 * r_min;
  s.box.servo.gain = scene.servo.gain;
}

StableStep apply_time_step(const Scene& scene, Simulation& s) {
  const StableStep stable = stable_step(s.grains, s.material, s.force_terms_omega2());
  if (scene.dt && *scene.dt > stable.dt_crit && !scene.stability_study)
    throw SceneError(scene.path + ": key 'run.dt': expected at most the stability limit dt_crit = " +
                     digits(stable.dt_crit, 6) + " s (docs/physics.md section 2), got " + digits(*scene.dt, 6) +
                     " s; set run.stability_study = true to run it anyway");
  s.dt = scene.dt ? *scene.dt : scene.dt_safety * stable.dt_crit;
  s.box.servo.max_speed = scene.servo.max_speed > 0.0 ? scene.servo.max_speed : default_servo_speed(s);
  return stable;
}

std::unique_ptr<PoreWaterTerm> build_pore_water(const Scene& scene, const Grains& g, const Box& box,
                                                pore::MeshReport* report) {
  try {
    return PoreWaterTerm::build(*scene.pore_water, g, box, report);
  } catch (const std::invalid_argument& e) {
    throw SceneError(scene.path + ": [pore_water]: the grains give no pore mesh: " + e.what() +
                     ": expected at least 4 grains not all in one plane, with cells away from the walls "
                     "when wall_cells = \"layer\"");
  }
}

StableStep set_up(const Scene& scene, Rng& rng, Simulation& s, pore::MeshReport* mesh) {
  build_state(scene, rng, s);
  apply_settings(scene, s);
  s.prepare();
  if (scene.pore_water) {
    s.force_terms.push_back(build_pore_water(scene, s.grains, s.box, mesh));
    s.refresh_forces();
  }
  return apply_time_step(scene, s);
}

}  // namespace quicksand
