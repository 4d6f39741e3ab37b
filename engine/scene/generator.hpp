// A loose random cloud of spheres without overlap (docs/physics.md section 5, step 1).
#pragma once

#include <vector>

#include "engine/scene/packing_file.hpp"
#include "engine/core/random.hpp"

namespace quicksand {

// A grading curve by mass, as a sieve analysis gives it: diameters (m, strictly increasing) and the
// fraction of the mass passing each (non-decreasing, 0 at the first and 1 at the last), linear in
// ln d between them (docs/physics.md section 5, step 1).
struct Grading {
  std::vector<double> diameter, passing;
  // Log-normal by mass with median d50 and coefficient of uniformity cu = D60 / D10, kept between
  // its 1% and 99% points (the grains a sample can hold: no dust, no boulders) and widened so that
  // the kept part has exactly that cu; 49 points.
  static Grading lognormal(double d50, double cu);
  // D_f: the diameter that the fraction f (0-1) of the mass passes.
  double diameter_passing(double fraction) const;
  bool operator==(const Grading&) const = default;
};

// `count` radii uniform by number in [r_min, r_max].
std::vector<double> draw_radii(std::int64_t count, double r_min, double r_max, Rng& rng);
// `count` radii drawn by number so that their mass follows the grading curve: within a segment the
// mass per unit ln d is constant, so the number per unit ln d goes as d^-3.
std::vector<double> draw_radii(std::int64_t count, const Grading& grading, Rng& rng);
// The grading of a set of grains: the fraction of their mass in grains of diameter <= d, and D_f.
double mass_passing(const std::vector<double>& radii, double diameter);
double diameter_passing(const std::vector<double>& radii, double fraction);
// Places the grains one by one at random positions inside [lo, hi] (whole spheres inside),
// rejecting overlaps; largest first, so the big ones still find room. Throws std::runtime_error if
// a grain finds no place (the cloud is too dense for random placement).
std::vector<PackedGrain> place_at_random(const std::vector<double>& radii, Vec3 lo, Vec3 hi, Rng& rng);

}  // namespace quicksand
