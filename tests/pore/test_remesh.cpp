// Remeshing (docs/physics.md section 3, "Remeshing"): the volume two tetrahedra share, against
// closed forms and a Monte Carlo estimate, and the water carried from one mesh of moved grains to
// a new Delaunay mesh of them: conserved, and a uniform pressure kept.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "engine/pore/remesh.hpp"
#include "engine/pore/tet_geometry.hpp"
#include "engine/pore/tet_overlap.hpp"
#include "pore_test_support.hpp"

namespace quicksand::pore {
namespace {

using test::random_points;

const Tet kCorner{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};

double volume(const Tet& t) { return std::abs(tet_volume(t[0], t[1], t[2], t[3])); }

Tet shifted(Tet t, const Vec3& by) {
  for (Vec3& x : t) x += by;
  return t;
}

// The corner simplex {x, y, z >= 0, x + y + z <= 1} and its translate by (a, b, c) >= 0 share
// {x >= a, y >= b, z >= c, x + y + z <= 1}: a simplex of side 1 - a - b - c.
TEST(TetOverlap, ShiftedSimplexMatchesTheClosedForm) {
  EXPECT_NEAR(overlap_volume(kCorner, kCorner), 1.0 / 6.0, 1e-15);
  const Tet flipped{kCorner[0], kCorner[1], kCorner[3], kCorner[2]};  // the other orientation
  EXPECT_NEAR(overlap_volume(kCorner, flipped), 1.0 / 6.0, 1e-15);
  for (const Vec3 by :
       {Vec3{0.25, 0, 0}, Vec3{0.1, 0.2, 0.3}, Vec3{0, 0.5, 0.05}, Vec3{0.3, 0.3, 0.3}}) {
    const double side = 1.0 - by.x - by.y - by.z;
    const double want = side * side * side / 6.0;
    EXPECT_NEAR(overlap_volume(kCorner, shifted(kCorner, by)), want, 1e-15)
        << by.x << " " << by.y << " " << by.z;
    EXPECT_NEAR(overlap_volume(shifted(kCorner, by), kCorner), want, 1e-15);
  }
  EXPECT_EQ(overlap_volume(kCorner, shifted(kCorner, {0.4, 0.4, 0.4})), 0.0);  // apart
  const Tet across{{{1, 1, 1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};              // shares a face
  EXPECT_EQ(overlap_volume(kCorner, across), 0.0);
  const Tet flat{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}};
  EXPECT_EQ(overlap_volume(kCorner, flat), 0.0);
}

// Random pairs against the fraction of 400 000 points of one that fall in the other (a standard
// error below 0.2% of the shared volume for the pairs kept): within 1%.
TEST(TetOverlap, RandomPairsMatchMonteCarlo) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto inside = [](const Tet& t, const Vec3& x) {
    const double v = tet_volume(t[0], t[1], t[2], t[3]);
    for (int k = 0; k < 4; ++k) {
      Tet s = t;
      s[k] = x;
      if (tet_volume(s[0], s[1], s[2], s[3]) * v < 0.0) return false;
    }
    return true;
  };
  int compared = 0;
  for (int pair = 0; pair < 400 && compared < 12; ++pair) {
    Tet a, b;
    for (Vec3& x : a) x = {u(rng), u(rng), u(rng)};
    for (Vec3& x : b) x = {0.3 + 0.5 * u(rng), 0.3 + 0.5 * u(rng), 0.3 + 0.5 * u(rng)};
    const double exact = overlap_volume(a, b);
    EXPECT_NEAR(exact, overlap_volume(b, a), 1e-14);
    EXPECT_LE(exact, std::min(volume(a), volume(b)) * (1 + 1e-14));
    if (exact < 0.3 * volume(b)) continue;  // Monte Carlo too coarse for small shares
    // Sample b by barycentric coordinates (uniform: sorted uniforms' gaps).
    const int samples = 400000;
    int hits = 0;
    for (int i = 0; i < samples; ++i) {
      std::array<double, 5> s{0.0, u(rng), u(rng), u(rng), 1.0};
      std::sort(s.begin() + 1, s.begin() + 4);
      Vec3 x{};
      for (int k = 0; k < 4; ++k) x += b[k] * (s[k + 1] - s[k]);
      hits += inside(a, x);
    }
    EXPECT_NEAR(exact / volume(b), static_cast<double>(hits) / samples, 0.01) << "pair " << pair;
    ++compared;
  }
  EXPECT_GE(compared, 5);
}

// A tetrahedron's overlaps with the cells of a Delaunay mesh that covers it sum to its volume.
TEST(TetOverlap, ACellIsTiledByAnotherMeshOfTheSamePoints) {
  const std::vector<Vec3> x = random_points(300, 0.05, 3);
  const PoreMesh mesh = build_pore_mesh(x, 1.0, 1, nullptr);
  const Tet probe{{{0.3, 0.3, 0.3}, {0.7, 0.35, 0.3}, {0.4, 0.7, 0.35}, {0.45, 0.4, 0.72}}};
  double sum = 0.0;
  for (const Cell& c : mesh.cells)
    sum += overlap_volume({x[c[0]], x[c[1]], x[c[2]], x[c[3]]}, probe);
  EXPECT_NEAR(sum, volume(probe), 1e-12 * volume(probe));
}

struct Moved {
  std::vector<Vec3> before, after;
};

// Grains of the unit cube sheared by `strain` along x with a jiggle: the old mesh's cells no
// longer Delaunay, some inverted.
Moved sheared(double strain, double jiggle) {
  Moved m;
  m.before = random_points(400, 0.05, 11);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, jiggle);
  for (const Vec3& p : m.before)
    m.after.push_back({p.x + strain * (p.z - 0.5) + n(rng), p.y + n(rng), p.z + n(rng)});
  return m;
}

struct Water {
  std::vector<double> water, reference;
};

Water undrained(const PoreMesh& mesh, double pressure, double kw, const std::vector<Vec3>& x) {
  // u = -Kw (V - V0) / V0 with V the part's volume at x: V0 = V / (1 - u / Kw).
  Water w;
  for (const double v : test::part_volumes(mesh, x))
    w.reference.push_back(v / (1.0 - pressure / kw));
  w.water = w.reference;
  return w;
}

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

// With a boundary layer the water the new parts and the layer hold is the old total to round-off,
// and a uniform pressure (the parts' and the layer's) is every new part's pressure to 1e-9 of Kw.
TEST(CarryWater, ConservesTheWaterAndKeepsAUniformPressure) {
  const Moved m = sheared(0.2, 0.01);
  const PoreMesh old = build_pore_mesh(m.before, 12.0, 1, nullptr);
  const PoreMesh fresh = build_pore_mesh(m.after, 12.0, 1, nullptr);
  const double kw = 1e7, u = 2.5e4, box = 1.3;
  const Water w = undrained(old, u, kw, m.after);
  double cells = 0.0;
  for (const double v : test::part_volumes(old, m.after)) cells += v;
  const LayerWater layer{(box - cells) / (1.0 - u / kw), (box - cells) / (1.0 - u / kw),
                         box - cells};
  const CarriedWater got = carry_water({old, w.water, w.reference, layer}, fresh, m.after);
  ASSERT_EQ(got.cell_reference.size(), fresh.cells.size());
  ASSERT_EQ(got.part_water.size(), static_cast<std::size_t>(fresh.n_parts));
  ASSERT_TRUE(got.layer.has_value());
  const double before = sum(w.water) + layer.water;
  EXPECT_NEAR(sum(got.part_water) + got.layer->water, before, 1e-14 * before);
  EXPECT_NEAR(sum(got.cell_reference) + got.layer->reference, before, 1e-14 * before);
  std::vector<double> v0(static_cast<std::size_t>(fresh.n_parts), 0.0);
  for (std::size_t c = 0; c < fresh.cells.size(); ++c) v0[fresh.part[c]] += got.cell_reference[c];
  const std::vector<double> v = test::part_volumes(fresh, m.after);
  for (std::int32_t p = 0; p < fresh.n_parts; ++p) {
    EXPECT_NEAR(-kw * (v[p] - v0[p]) / v0[p], u, 1e-9 * kw) << "part " << p;
    EXPECT_DOUBLE_EQ(v0[p], got.part_water[p]);  // undrained: the water is V0
  }
  double new_cells = 0.0;
  for (const double x : v) new_cells += x;
  EXPECT_NEAR(-kw * (box - new_cells - got.layer->reference) / got.layer->reference, u, 1e-9 * kw);
}

// Unequal pressures are averaged, never invented: every new part's pressure lies within the old
// range, the volume-weighted mean pressure of the cells within 2% of the old one, and a grain
// sees the same pressure (the mean over its cells) within a tenth of the field's spread on
// average. Without a layer the water outside the old hull comes in free, at u = 0.
TEST(CarryWater, AveragesAFieldWithoutInventingPressures) {
  const Moved m = sheared(0.1, 0.005);
  const PoreMesh old = build_pore_mesh(m.before, 12.0, 2, nullptr);
  const PoreMesh fresh = build_pore_mesh(m.after, 12.0, 2, nullptr);
  const double kw = 1e7;
  // A pressure that varies along x across the sample: 0 to 1e5 Pa by part centroid.
  std::vector<double> part_u(static_cast<std::size_t>(old.n_parts), 0.0), count(part_u.size(), 0.0);
  for (std::size_t c = 0; c < old.cells.size(); ++c) {
    for (const std::int32_t g : old.cells[c]) part_u[old.part[c]] += m.after[g].x;
    count[old.part[c]] += 4;
  }
  Water w;
  const std::vector<double> v_old = test::part_volumes(old, m.after);
  for (std::size_t p = 0; p < part_u.size(); ++p) {
    part_u[p] = 1e5 * std::clamp(part_u[p] / count[p], 0.0, 1.0);
    w.reference.push_back(v_old[p] / (1.0 - part_u[p] / kw));
  }
  w.water = w.reference;
  const CarriedWater got = carry_water({old, w.water, w.reference, std::nullopt}, fresh, m.after);
  EXPECT_FALSE(got.layer.has_value());
  std::vector<double> v0(static_cast<std::size_t>(fresh.n_parts), 0.0);
  for (std::size_t c = 0; c < fresh.cells.size(); ++c) v0[fresh.part[c]] += got.cell_reference[c];
  const std::vector<double> v_new = test::part_volumes(fresh, m.after);
  std::vector<double> new_u(v0.size());
  double uv_old = 0.0, uv_new = 0.0;
  for (std::size_t p = 0; p < v0.size(); ++p) {
    new_u[p] = -kw * (v_new[p] - v0[p]) / v0[p];
    EXPECT_GE(new_u[p], -1e-6);
    EXPECT_LE(new_u[p], 1e5 * (1 + 1e-9));
    uv_new += new_u[p] * v_new[p];
  }
  for (std::size_t p = 0; p < part_u.size(); ++p) uv_old += part_u[p] * v_old[p];
  EXPECT_NEAR(uv_new, uv_old, 0.02 * uv_old);
  // Each grain's pressure: the volume-weighted mean of its cells' parts.
  auto grain_pressure = [&](const PoreMesh& mesh, const std::vector<double>& u) {
    std::vector<double> uv(m.after.size(), 0.0), vv(m.after.size(), 0.0);
    for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
      const double v = std::abs(test::det_volume(m.after, mesh.cells[c]));
      for (const std::int32_t g : mesh.cells[c]) {
        uv[g] += u[mesh.part[c]] * v;
        vv[g] += v;
      }
    }
    for (std::size_t g = 0; g < uv.size(); ++g) uv[g] = vv[g] > 0 ? uv[g] / vv[g] : 0.0;
    return uv;
  };
  const std::vector<double> a = grain_pressure(old, part_u), b = grain_pressure(fresh, new_u);
  double diff = 0.0;
  for (std::size_t g = 0; g < a.size(); ++g) diff += std::abs(a[g] - b[g]);
  EXPECT_LT(diff / a.size(), 0.1 * 1e5);
}

// Remeshing grains that have not moved gives the same cells, each in its old part (numbered as
// before), with its old V0 to round-off, and no water moves; after a shear, each new part keeps
// most of its old part's volume (the inherited parts follow the water, METIS's would not).
TEST(Remesh, InheritsTheOldPartsAndTheirWater) {
  const Moved m = sheared(0.05, 0.002);
  const PoreMesh old = build_pore_mesh(m.before, 12.0, 1, nullptr);
  const Water w = undrained(old, 1e4, 1e7, m.before);
  const Remeshed same = remesh({old, w.water, w.reference, std::nullopt}, m.before);
  EXPECT_EQ(same.mesh.cells, old.cells);
  EXPECT_EQ(same.mesh.part, old.part);
  EXPECT_EQ(same.mesh.n_parts, old.n_parts);
  for (std::int32_t p = 0; p < old.n_parts; ++p)
    EXPECT_NEAR(same.water.part_water[p], w.water[p], 1e-12 * w.water[p]);

  const Water moved = undrained(old, 1e4, 1e7, m.after);
  const Remeshed fresh = remesh({old, moved.water, moved.reference, std::nullopt}, m.after);
  EXPECT_NE(fresh.mesh.cells, old.cells);
  // By volume, how much of each new part lies in its main old part (the parts are renumbered).
  const CellWater shares =
      carry_to_cells({old, moved.water, moved.reference, std::nullopt}, fresh.mesh.cells, m.after);
  std::map<std::pair<std::int32_t, std::int32_t>, double> by_pair;  // (new, old) -> volume
  double all = 0.0;
  for (std::size_t d = 0; d < fresh.mesh.cells.size(); ++d) {
    const double v = std::abs(test::det_volume(m.after, fresh.mesh.cells[d]));
    by_pair[{fresh.mesh.part[d], shares.old_part[d]}] += v;
    all += v;
  }
  std::vector<double> main_share(static_cast<std::size_t>(fresh.mesh.n_parts), 0.0);
  for (const auto& [key, v] : by_pair) main_share[key.first] = std::max(main_share[key.first], v);
  EXPECT_GT(sum(main_share) / all, 0.9);
}

TEST(CarryWater, RejectsWaterThatDoesNotFitTheMesh) {
  const std::vector<Vec3> x = random_points(50, 0.1, 4);
  const PoreMesh mesh = build_pore_mesh(x, 4.0, 1, nullptr);
  const std::vector<double> short_water(static_cast<std::size_t>(mesh.n_parts) - 1, 1.0);
  const std::vector<double> right(static_cast<std::size_t>(mesh.n_parts), 1.0);
  EXPECT_THROW(carry_water({mesh, short_water, right, std::nullopt}, mesh, x),
               std::invalid_argument);
  const std::vector<Vec3> fewer(x.begin(), x.end() - 1);
  EXPECT_THROW(carry_water({mesh, right, right, std::nullopt}, mesh, fewer), std::invalid_argument);
}

}  // namespace
}  // namespace quicksand::pore
