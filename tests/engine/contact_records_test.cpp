// The flat contact and pore-cell records a snapshot writes (engine/core/contact_records.hpp,
// pore_records): each field against its definition on hand-built assemblies (docs/physics.md section 1),
// and the Christoffersen stress recomputed from the records alone equal to measure's (section 4).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/contact_records.hpp"
#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

constexpr double kR = 1e-3, kDelta = 1e-6, kKn = 1e6, kDensity = 3000.0;

double mass(double r) { return kDensity * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// Two grains overlapping by kDelta along x (i at the origin) in a box far from them; j moves
// towards i at `approach` m/s (the dashpot then pushes them apart).
Simulation pair(double ri, double rj, double approach) {
  Simulation s;
  s.material = {kKn, kKn, 0.5, 0.5, 0.0, 1.0};
  s.grains.add(0, {0, 0, 0}, ri, kDensity);
  s.grains.add(1, {ri + rj - kDelta, 0, 0}, rj, kDensity);
  s.grains.velocity[1] = {-approach, 0, 0};
  s.box = Box::around({-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  s.dt = 1e-8;
  s.skin = 1e-5;
  s.prepare(false);
  return s;
}

// Relative tolerance 1e-12 where a record is the same arithmetic as its definition up to a few
// roundings; 1e-9 where an overlap of 1e-6 m is recomputed from positions of ~1e-3 m (13 digits).
void expect_near(const Vec3& a, const Vec3& b, double tolerance) {
  const double scale = std::max(norm(b), 1e-300);
  EXPECT_LE(norm(a - b), tolerance * scale) << "(" << a.x << ", " << a.y << ", " << a.z
                                            << ") against (" << b.x << ", " << b.y << ", " << b.z << ")";
}

TEST(ContactRecords, GrainPairFields) {
  const double ri = kR, rj = 0.5 * kR, speed = 0.01;
  const Simulation s = pair(ri, rj, speed);
  const std::vector<ContactRecord> r = contact_records(s);
  ASSERT_EQ(r.size(), 1u);
  const ContactRecord& c = r[0];
  const double d = ri + rj - kDelta;
  EXPECT_EQ(c.wall, -1);
  EXPECT_EQ(c.id_i, 0);
  EXPECT_EQ(c.id_j, 1);
  expect_near(c.branch, {d, 0, 0}, 1e-12);
  // The contact point on the plane of the intersection circle (the radical plane, 0.99966677785 mm
  // from x_i for these radii: measure_test.cpp), not half way.
  expect_near(c.contact_point, {0.99966677785190e-3, 0, 0}, 1e-12);
  EXPECT_NEAR(c.overlap, kDelta, 1e-9 * kDelta);
  // Force on j: elastic kn delta along +x (i pushes j away), no friction at rest.
  expect_near(c.normal_force, {kKn * kDelta, 0, 0}, 1e-9);
  EXPECT_EQ(c.tangential_force, Vec3{});
  // Guard: the dashpot as contacts.cpp writes it, m_e gamma_n times the approach speed, pushing j
  // away from i (Eqs. 4-5). Verified by Collision.*ReboundWithRestitution.
  const double me = mass(ri) * mass(rj) / (mass(ri) + mass(rj));
  const double expected = s.material.damping_factor() * std::sqrt(kKn * me) * speed;
  expect_near(c.viscous_force, {expected, 0, 0}, 1e-12);
  EXPECT_FALSE(c.sliding);
}

TEST(ContactRecords, SlidingIsTheCoulombCap) {
  // j moves along y past i: at 100 m/s one step of 1e-8 s stretches the spring by 1e-6 m, whose
  // kt xi of 1 N is over the cap mu kn delta = 0.5 N (slides); at 1e-3 m/s it sticks.
  for (const double speed : {100.0, 1e-3}) {
    Simulation s = pair(kR, kR, 0.0);
    s.grains.velocity[1] = {0, speed, 0};
    s.advance();
    const std::vector<ContactRecord> r = contact_records(s);
    ASSERT_EQ(r.size(), 1u);
    const double cap = s.material.mu * norm(r[0].normal_force);
    EXPECT_EQ(r[0].sliding, speed == 100.0) << "speed " << speed;
    if (r[0].sliding) EXPECT_NEAR(norm(r[0].tangential_force), cap, 1e-12 * cap);
    else EXPECT_LT(norm(r[0].tangential_force), 0.1 * cap);
  }
}

// mobilised_contacts counts what the records call sliding, and the rolling moments at their cap
// eta mu Fn = 0.5 N: j sliding past i (100 m/s along y) slides but does not roll; spun about z at
// 1e5 rad/s it stretches the rolling spring by R_e w dt = 5e-7 m a step, whose 0.06 N grow past the
// cap within ten steps; at 1e-3 m/s neither.
TEST(ContactRecords, MobilisedContactsAreThoseAtTheirCaps) {
  struct Case {
    Vec3 v, w;
    int steps;
    std::size_t sliding, rolling;
  };
  for (const Case& c : {Case{{0, 100.0, 0}, {}, 1, 1, 0}, Case{{0, 1e-3, 0}, {}, 1, 0, 0},
                        Case{{}, {0, 0, 1e5}, 10, 1, 1}}) {
    Simulation s = pair(kR, kR, 0.0);
    s.material.rolling_stiffness = 0.12;
    s.grains.velocity[1] = c.v;
    s.grains.angular_velocity[1] = c.w;
    for (int k = 0; k < c.steps; ++k) s.advance();
    const MobilisedContacts m = mobilised_contacts(s);
    EXPECT_EQ(m.contacts, 1u);
    EXPECT_EQ(m.sliding, c.sliding) << c.v.y << " " << c.w.z;
    EXPECT_EQ(m.rolling, c.rolling) << c.v.y << " " << c.w.z;
    EXPECT_EQ(m.either, std::max(c.sliding, c.rolling));
    EXPECT_EQ(contact_records(s)[0].sliding, c.sliding == 1);
  }
}

TEST(ContactRecords, WallContactFields) {
  // A grain pressing by kDelta on the x_min wall (at x = 0) while moving into it.
  Simulation s;
  s.material = {kKn, kKn, 0.5, 0.5, 0.0, 1.0};
  s.grains.add(7, {kR - kDelta, 0.005, 0.005}, kR, kDensity);
  s.grains.velocity[0] = {-0.01, 0, 0};
  s.box = Box::around({0, 0, 0}, {0.01, 0.01, 0.01});
  s.dt = 1e-8;
  s.skin = 1e-5;
  s.prepare(false);
  const std::vector<ContactRecord> r = contact_records(s);
  ASSERT_EQ(r.size(), 1u);
  const ContactRecord& c = r[0];
  EXPECT_EQ(c.wall, 0);
  EXPECT_EQ(c.id_i, 7);
  EXPECT_EQ(c.id_j, -1);
  // From the centre to the contact point on the plane; the grain pushes the wall outward (-x).
  expect_near(c.branch, {-(kR - kDelta), 0, 0}, 1e-12);
  expect_near(c.contact_point, {0, 0.005, 0.005}, 1e-12);
  EXPECT_NEAR(c.overlap, kDelta, 1e-9 * kDelta);
  expect_near(c.normal_force, {-kKn * kDelta, 0, 0}, 1e-9);
  EXPECT_EQ(c.tangential_force, Vec3{});
  // Guard: the wall dashpot with the grain's mass as m_e (walls.hpp). Verified by
  // Collision.GrainReboundsFromAFixedWallWithRestitution.
  const double expected = s.material.damping_factor() * std::sqrt(kKn * mass(kR)) * 0.01;
  expect_near(c.viscous_force, {-expected, 0, 0}, 1e-12);
  // Its total is what the wall law put on the wall.
  EXPECT_NEAR(s.box.walls[kXMin].force, -(c.normal_force + c.viscous_force).x, 1e-12 * kKn * kDelta);
}

TEST(ContactRecords, RecordsGiveMeasuresStress) {
  // The dense packing in its walls after 200 steps of random motion (friction springs set, some
  // sliding): sum over the records of f (x) b / V, symmetrised, equals contact_stress with wall
  // contacts, and the counts equal contact_counts. Tolerance 1e-12 relative (the two sums differ
  // only in their order). Guard: both come from the same pair and wall contact code; the stress
  // and the counts are verified by Measure.BoundaryStressOfAGrainBetweenTwoWalls and
  // Measure.CoordinationWithAndWithoutRattlers (hand values).
  const test::SingleThread serial;
  Simulation s;
  test::load_packing(s, test::paper_material(0.2, 0.2), 0.3);
  s.prepare();
  test::randomise_velocities(s.grains, 0.01, 10.0, 7);
  for (int k = 0; k < 200; ++k) s.advance();
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  std::size_t walls = 0, pairs = 0, sliding = 0;
  for (const ContactRecord& c : contact_records(s)) {
    const Vec3 f = c.normal_force + c.tangential_force;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) sum(a, b) += f[a] * c.branch[b];
    (c.wall >= 0 ? walls : pairs) += 1;
    sliding += c.sliding;
  }
  const Eigen::Matrix3d from_records = 0.5 * (sum + sum.transpose()) / s.box.volume();
  const Eigen::Matrix3d measured = contact_stress(s);
  EXPECT_LE((from_records - measured).norm(), 1e-12 * measured.norm());
  const ContactCounts n = contact_counts(s);
  std::size_t count_pairs = 0, count_walls = 0;
  for (std::size_t i = 0; i < s.grains.size(); ++i) {
    count_pairs += n.grains[i];
    count_walls += n.walls[i];
  }
  EXPECT_EQ(2 * pairs, count_pairs);
  EXPECT_EQ(walls, count_walls);
  EXPECT_GT(walls, 0u);
  EXPECT_GT(sliding, 0u);
}

TEST(ContactRecords, PoreCells) {
  // The packing with pore water, squeezed by moving the x_max wall in for 200 steps: each cell
  // record carries its part's pressure and its own volumes, and the records add up to the
  // constraint's sums. Guards (the records are copies of the constraint's values); the volumes
  // are verified by PoreConstraint.EachPartsPressureIsMinusKwTimesItsStrain (Eigen determinants),
  // the strain's sign here: the squeezed cells' strain is positive (compression positive).
  const test::SingleThread serial;
  Simulation s;
  test::load_packing(s, test::paper_material(0.2, 0.2), 0.3);
  s.prepare();
  EXPECT_TRUE(pore_records(s).empty());  // dry
  s.force_terms.push_back(PoreWaterTerm::build({10e6, 33, 1}, s.grains, s.box, nullptr));
  s.refresh_forces();
  s.box.walls[kXMax].control = WallControl::velocity;
  s.box.walls[kXMax].inward_speed = 0.01;
  for (int k = 0; k < 200; ++k) s.advance();
  const pore::PoreConstraint& c = find_pore_water(s)->constraint();
  const std::vector<PoreCellRecord> cells = pore_records(s);
  ASSERT_EQ(cells.size(), c.n_cells());
  double uv = 0.0, volume = 0.0, reference = 0.0;
  std::size_t inverted = 0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const PoreCellRecord& r = cells[k];
    EXPECT_EQ(r.grains, c.mesh().cells[k]);
    EXPECT_EQ(r.partition, c.part_of_cell(k));
    EXPECT_EQ(r.pore_pressure, c.part_pressure(r.partition));
    EXPECT_EQ(r.volume, c.cell_volume(k));
    EXPECT_EQ(r.reference_volume, c.mesh().reference_volume[k]);
    EXPECT_DOUBLE_EQ(r.volumetric_strain, 1.0 - r.volume / r.reference_volume);
    EXPECT_EQ(r.inverted, r.volume <= 0.0);
    uv += r.pore_pressure * r.volume;
    volume += r.volume;
    reference += r.reference_volume;
    inverted += r.inverted;
  }
  // The boundary layer's water is no cell: the cells and the layer make the whole.
  EXPECT_NEAR(uv + c.layer_pressure() * c.layer_volume(), c.pressure_volume_sum(),
              1e-12 * std::abs(c.pressure_volume_sum()));
  EXPECT_GT(c.pressure_volume_sum(), 0.0);  // compressed: the water pushes back
  EXPECT_EQ(inverted, c.inverted_cells());
  ASSERT_LT(volume, reference);  // the wall moved in
  double weighted_strain = 0.0;
  for (const PoreCellRecord& r : cells) weighted_strain += r.volumetric_strain * r.reference_volume / reference;
  EXPECT_NEAR(weighted_strain, 1.0 - volume / reference, 1e-12);
  EXPECT_GT(weighted_strain, 0.0);
}

}  // namespace
}  // namespace quicksand
