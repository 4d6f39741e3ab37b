#include "engine/core/contact_records.hpp"

#include "engine/core/contact_geometry.hpp"
#include "engine/core/contact_law.hpp"

namespace quicksand {
namespace {

// The dashpot part from the law itself (contact_batch.hpp) at the state's velocities: evaluated
// with dt = 0 on a copy of the springs, so nothing is advanced; without rolling, whose spring
// makes torques only.
Vec3 viscous_on_j(const Simulation& s, std::size_t p, const ContactConstants& at_rest) {
  const Grains& g = s.grains;
  const auto i = s.contacts().first()[p], j = s.contacts().second()[p];
  Vec3 tangential = s.contacts().tangential_springs()[p];
  Vec3 rolling;
  PairResponse r;
  evaluate_pair<false>(at_rest, g.position[i], g.position[j], g.velocity[i], g.velocity[j],
                       g.angular_velocity[i], g.angular_velocity[j], g.radius[i], g.radius[j],
                       s.contacts().dashpots()[p], tangential, rolling, r);
  return -r.viscous;
}

}  // namespace

std::vector<ContactRecord> contact_records(const Simulation& s) {
  const Grains& g = s.grains;
  const Material& m = s.material;
  const ContactConstants at_rest = ContactConstants::of(m, 0.0);
  std::vector<ContactRecord> out;
  for (std::size_t p = 0; p < s.contacts().listed(); ++p) {
    const PairContact c = pair_contact(s, p);
    if (!c.touching) continue;
    ContactRecord r;
    r.i = s.contacts().first()[p];
    r.j = s.contacts().second()[p];
    r.id_i = g.id[r.i];
    r.id_j = g.id[r.j];
    r.contact_point = contact_point(s, p, c.branch);
    r.branch = c.branch;
    r.normal_force = c.normal_force;
    r.tangential_force = c.friction_force;
    r.viscous_force = viscous_on_j(s, p, at_rest);
    r.overlap = c.overlap;
    r.sliding = at_cap(norm(c.friction_force), m.mu * norm(c.normal_force));
    out.push_back(r);
  }
  const auto wall_dashpot = s.contacts().wall_dashpots();  // the forces' own, as the pairs'
  for (std::size_t i = 0; i < g.size(); ++i) {
    for_each_wall_contact(s, i, [&](const WallContact& c) {
      ContactRecord r;
      r.i = static_cast<std::int32_t>(i);
      r.id_i = g.id[i];
      r.wall = c.wall;
      r.branch = c.gap * c.normal;
      r.contact_point = g.position[i] + r.branch;
      r.normal_force = (m.kn * c.overlap) * c.normal;
      r.viscous_force = (wall_dashpot[i] *
                         s.box.approach_speed(c.wall, g.velocity[i])) * c.normal;
      r.overlap = c.overlap;
      out.push_back(r);
    });
  }
  return out;
}

}  // namespace quicksand
