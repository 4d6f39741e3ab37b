// A loose random cloud of spheres without overlap (docs/physics.md section 5, step 1).
#pragma once

#include <vector>

#include "engine/scene/packing_file.hpp"
#include "engine/core/random.hpp"

namespace quicksand {

// `count` radii uniform by number in [r_min, r_max].
std::vector<double> draw_radii(std::int64_t count, double r_min, double r_max, Rng& rng);
// Places the grains one by one at random positions inside [lo, hi] (whole spheres inside),
// rejecting overlaps; largest first, so the big ones still find room. Throws std::runtime_error if
// a grain finds no place (the cloud is too dense for random placement).
std::vector<PackedGrain> place_at_random(const std::vector<double>& radii, Vec3 lo, Vec3 hi, Rng& rng);

}  // namespace quicksand
