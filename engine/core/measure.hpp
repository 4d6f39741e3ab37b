// Measurements as pure functions of the state (docs/physics.md section 4), for tests, the recorder and
// stop conditions. Sums go through deterministic_sum, so they do not depend on the thread count.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "engine/core/simulation.hpp"

namespace quicksand {

struct Energies {
  double kinetic = 0.0;  // J, translation + rotation
  double contact = 0.0;  // J, normal, tangential and rolling springs of grain-grain contacts
  double wall = 0.0;     // J, normal springs of wall contacts
  double force_terms = 0.0;   // J, stored by the extra force terms (pore water)
  double total() const { return kinetic + contact + wall + force_terms; }
};
Energies energies(const Simulation& s);

Vec3 linear_momentum(const Grains& g);
Vec3 angular_momentum(const Grains& g);  // about the origin, orbital + spin

// Love-Weber / Christoffersen sum of f (outer) b over the grain-grain contacts (f the elastic
// normal + friction force i exerts on j, b = x_j - x_i) and, with walls, the wall contacts (f the
// force of the grain on the wall, b from the centre to the contact point on the plane). Divided by
// the box volume and symmetrised: the effective stress, compression positive, Pa.
Eigen::Matrix3d contact_stress(const Simulation& s, bool with_walls = true);
// A sub-volume to measure in: a box or a sphere, with its volume.
struct Region {
  enum class Shape { box, sphere } shape = Shape::box;
  Vec3 lo, hi;         // box corners, m
  Vec3 centre;         // sphere centre, m
  double radius = 0.0; // sphere radius, m
  static Region box(Vec3 lo, Vec3 hi) { return {Shape::box, lo, hi, {}, 0.0}; }
  static Region sphere(Vec3 centre, double radius) { return {Shape::sphere, {}, {}, centre, radius}; }
  bool contains(const Vec3& x) const;
  double volume() const;
};
// The same sum over the grain-grain contacts whose contact point (on the plane of the
// intersection circle) lies inside the region, divided by the region's volume (docs/physics.md s. 4).
Eigen::Matrix3d contact_stress(const Simulation& s, const Region& region);

// The average-stress theorem's side (docs/physics.md, "Stress"): minus the sum of x (outer) F over
// the wall contacts, F the wall's force on the grain at the contact point x, taken from the box's
// centre, over the box volume; symmetrised, compression positive, Pa. At rest it equals the
// whole-sample contact_stress, off-diagonal terms included; unlike wall_stress it sees where on a
// wall its load sits.
Eigen::Matrix3d boundary_stress(const Simulation& s);

// How evenly a sample carries its stress (docs/physics.md, "Homogeneity"). Effective mean stresses
// p' (Pa) of the whole sample (walls included), of the central cube of half the box's side, and of
// the 27 windows tiling the box inset by one largest grain diameter from every wall (x fastest),
// where the grain-grain sum alone sees the whole load; sub-volumes as contact_stress(s, region).
// `band`: the rest, the band along the walls outside the windows (wall contacts included), over its
// volume; it tells a wall effect (a soft band, every window alike) from an uneven interior.
struct Homogeneity {
  double whole = 0.0, centre = 0.0, band = 0.0;
  std::array<double, 27> windows{};
  double centre_ratio() const { return centre / whole; }
  double band_ratio() const { return band / whole; }
  double window_mean() const;
  // Standard deviation over the mean of the windows' p'.
  double window_spread() const;
  double window_min() const;
  double window_max() const;
};
Homogeneity homogeneity(const Simulation& s);

// Axial strain of the box from its reference length, compression positive.
inline double axial_strain(const Box& box) {
  return 1.0 - box.length(kAxialAxis) / box.reference_length[kAxialAxis];
}

// Diagonal stress tensor from the wall forces (force on a wall over its current area), Pa.
Eigen::Matrix3d wall_stress(const Box& box);

// Contacts per grain: grain-grain ones and wall ones, by local index.
struct ContactCounts {
  std::vector<int> grains, walls;
};
ContactCounts contact_counts(const Simulation& s);

// Coordination numbers (docs/physics.md section 4): cn = 2 (grain-grain contacts) / grains; cn_mech
// leaves out the rattlers (fewer than 2 contacts, wall contacts counted) in one pass, then
// 2 (grain-grain contacts among the rest) / (the rest). On a rank's share a collective: its own
// grains' counts, a ghost's rattler status from its owner (Halo::fill_ghosts), summed over the ranks.
// The grain-grain contacts whose friction (mu Fn) or rolling moment (eta mu Fn, with rolling
// resistance on) is at its cap: they give way at once, so a packing with too few others has
// motions that nothing resists.
struct MobilisedContacts {
  std::size_t contacts = 0, sliding = 0, rolling = 0, either = 0;
};
MobilisedContacts mobilised_contacts(const Simulation& s);

struct Coordination {
  double cn = 0.0, cn_mech = 0.0;
  std::size_t rattlers = 0;
};
Coordination coordination(const Simulation& s);
// The rattlers of docs/physics.md section 4: grains with fewer than 2 contacts, wall contacts counted.
std::vector<bool> rattlers(const ContactCounts& n);
// Kinetic energy (translation + rotation) of the grains that carry load, rattlers left out: a
// rattler spins freely in its cage (only sliding dissipates rotation) and says nothing about
// whether the skeleton is at rest (docs/physics.md section 5, "at rest").
double skeleton_kinetic_energy(const Simulation& s);

// Mean resultant force on the free grains over the mean grain-grain contact force.
double unbalanced_force_ratio(const Simulation& s);

// The largest overlap of two touching grains over the smaller radius (0 with none), from the
// state: a restored state, which has not stepped yet, measures what the run measured there. On a
// rank's share the largest over the ranks.
double max_overlap_ratio(const Simulation& s);

// Pressure p = tr/3 and deviator q of docs/physics.md Eqs. 1-2 from a stress tensor.
struct StressInvariants {
  double p, q;
};
StressInvariants invariants(const Eigen::Matrix3d& sigma);

}  // namespace quicksand
