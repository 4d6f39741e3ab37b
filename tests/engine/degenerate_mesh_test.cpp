// Pore water on degenerate tessellations (docs/physics.md section 3 item 1): lattice packings whose
// centres are cospherical (Delaunay ties that floating-point centres turn into slivers of V0 near 0
// or even below it) and grains whose centres lie in one plane on a wall. The constraint divides only
// by a part's V0_P, never by one cell's: built on such packings and squeezed for a few hundred
// steps, nothing may turn NaN or infinite and the energy must stay within what the walls supplied.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

constexpr double kRadius = 0.5e-3;  // m, every grain
// Centre spacing: 1e-4 R of overlap per contact, about what 5 kPa gives these grains (docs/physics.md
// section 2), so the skeleton is loaded from the first step.
constexpr double kSpacing = 2.0 * kRadius * (1.0 - 0.5e-4);

struct Lattice {
  std::string name;
  std::vector<Vec3> centres;
};

// n^3 grains on a simple cubic lattice (every cube's 8 corners cospherical); `jitter` (of R) moves
// every grain but those of the bottom layer, which stay coplanar on the z_min wall. A jitter of
// 1e-12 R leaves ties that rounding decides (slivers of V0 near 0), 1e-3 R flat but real slivers.
Lattice cubic(std::string name, int n, double jitter) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-jitter * kRadius, jitter * kRadius);
  Lattice l{std::move(name), {}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Vec3 x{kRadius + i * kSpacing, kRadius + j * kSpacing, kRadius + k * kSpacing};
        if (k > 0) x += Vec3{u(rng), u(rng), u(rng)};
        l.centres.push_back(x);
      }
  return l;
}

// Hexagonal close packing: triangular layers in ABAB order (every tetrahedral and octahedral hole's
// corners cospherical), n x n grains per layer, `layers` layers; the bottom layer rests on z_min.
Lattice hexagonal_close(int n, int layers) {
  Lattice l{"hexagonal close packing", {}};
  const double row = kSpacing * std::sqrt(3.0) / 2.0, layer = kSpacing * std::sqrt(2.0 / 3.0);
  for (int k = 0; k < layers; ++k) {
    const double shift_x = (k % 2) * 0.5 * kSpacing, shift_y = (k % 2) * kSpacing / std::sqrt(12.0);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        l.centres.push_back({kRadius + i * kSpacing + (j % 2) * 0.5 * kSpacing + shift_x,
                             kRadius + j * row + shift_y, kRadius + k * layer});
  }
  return l;
}

// The lattice in walls that touch its outermost grains (1e-4 R of overlap, as between grains).
void load(Simulation& s, const Lattice& l) {
  s.material = test::paper_material(/*mu=*/0.2, /*e=*/0.2, /*beta=*/0.12);
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t k = 0; k < l.centres.size(); ++k) {
    s.grains.add(static_cast<std::int64_t>(k), l.centres[k], kRadius, test::kDensity);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], l.centres[k][a] - kRadius * (1.0 - 1e-4));
      hi[a] = std::max(hi[a], l.centres[k][a] + kRadius * (1.0 - 1e-4));
    }
  }
  s.box = Box::around(lo, hi);
  s.skin = 0.1 * kRadius;
  s.prepare();
}

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Built with Nc = 33 and 3 at Kw = 10 MPa, then z_max pushed in at 0.05 m/s (5e-3 R of axial
// displacement over 500 steps at 0.3 dt_crit) with the other walls fixed.
TEST(DegenerateMesh, LatticesBuildAndRunFinite) {
  const test::SingleThread serial;
  for (const Lattice& lattice :
       {cubic("simple cubic", 6, 0.0), cubic("cubic, ties left to rounding", 6, 1e-12),
        cubic("cubic, jittered above a coplanar wall layer", 6, 1e-3), hexagonal_close(7, 5)}) {
    for (const double nc : {33.0, 3.0}) {
      SCOPED_TRACE(lattice.name + ", Nc = " + std::to_string(nc));
      Simulation s;
      load(s, lattice);
      pore::MeshReport report;
      s.force_terms.push_back(PoreWaterTerm::build({10e6, nc, 1}, s.grains, s.box, &report));
      s.refresh_forces();
      const pore::PoreConstraint& water = find_pore_water(s)->constraint();
      const double bound = s.force_terms_omega2();
      ASSERT_TRUE(std::isfinite(bound) && bound > 0.0) << bound;
      const StableStep stable = stable_step(s.grains, s.material, bound);
      s.dt = Scene{}.dt_safety * stable.dt_crit;
      s.box.walls[kZMax].control = WallControl::velocity;
      s.box.walls[kZMax].inward_speed = 0.05;
      const std::size_t inverted_at_start = water.inverted_cells();
      const double e0 = energies(s).total();
      double max_ratio = 0.0, max_u = 0.0;
      for (int k = 0; k < 500; ++k) {
        s.advance();
        const Energies e = energies(s);
        ASSERT_TRUE(std::isfinite(e.total())) << "step " << k;
        // Damping only takes energy away; velocity Verlet's bounded error at 0.3 dt_crit is below
        // 1e-3 of it (docs/testing.md, Conservation), asked: within 1% of the start plus the walls' work.
        max_ratio = std::max(max_ratio, e.total() / (e0 + s.wall_work));
      }
      for (std::int32_t p = 0; p < water.n_parts(); ++p) {
        ASSERT_TRUE(std::isfinite(water.part_pressure(p))) << "part " << p;
        max_u = std::max(max_u, std::abs(water.part_pressure(p)));
      }
      for (std::size_t i = 0; i < s.grains.size(); ++i) {
        ASSERT_TRUE(finite(s.grains.position[i]) && finite(s.grains.force[i])) << "grain " << i;
      }
      EXPECT_LT(max_ratio, 1.01);
      EXPECT_GT(max_u, 0.0);  // the squeeze did press the water
      std::printf("%s, Nc %.0f: %zu cells (%zu slivers, smallest |V0| %.2e of the mean, %zu "
                  "inverted at the start), %d parts; dt_crit %.3e s (dry %.3e s); after 500 steps "
                  "max |u| %.3e Pa, max E / (E0 + W) %.4f, %zu inverted cells\n",
                  lattice.name.c_str(), nc, report.n_cells, report.n_slivers,
                  report.min_relative_volume, inverted_at_start, water.n_parts(),
                  stable.dt_crit, stable_step(s.grains, s.material).dt_crit, max_u, max_ratio,
                  water.inverted_cells());
    }
  }
}

}  // namespace
}  // namespace quicksand
