#include "engine/io/run_record.hpp"

#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"

namespace quicksand {

nlohmann::json describe(const Grading& g) { return {{"diameter", g.diameter}, {"passing", g.passing}}; }

namespace {

// The grains' grading by mass (m): D10, D30, D50, D60, and Cu = D60 / D10, Cc = D30^2 / (D10 D60).
nlohmann::json describe_grading(const std::vector<double>& radii) {
  if (radii.empty()) return nullptr;
  const double d10 = diameter_passing(radii, 0.1), d30 = diameter_passing(radii, 0.3),
               d50 = diameter_passing(radii, 0.5), d60 = diameter_passing(radii, 0.6);
  return {{"d10", d10}, {"d30", d30}, {"d50", d50}, {"d60", d60}, {"cu", d60 / d10},
          {"cc", d30 * d30 / (d10 * d60)}};
}

nlohmann::json describe(const Homogeneity& h) {
  return {{"p_eff", h.whole}, {"p_eff_centre", h.centre}, {"centre_ratio", h.centre_ratio()},
          {"p_eff_band", h.band}, {"band_ratio", h.band_ratio()},
          {"window_p_eff", h.windows}, {"window_spread", h.window_spread()},
          {"window_min_ratio", h.window_min() / h.window_mean()},
          {"window_max_ratio", h.window_max() / h.window_mean()}};
}

// run.json's "mobilised_contacts": the grain contacts at their friction or rolling cap.
nlohmann::json describe(const MobilisedContacts& m) {
  return {{"contacts", m.contacts}, {"sliding", m.sliding}, {"rolling", m.rolling}, {"either", m.either}};
}

}  // namespace

nlohmann::json describe_run(const Scene& sc, const Simulation& s, const StableStep& stable) {
  nlohmann::json j;
  j["scene_file"] = sc.path;
  j["seed"] = sc.seed;
  const GrainSource& g = sc.grains;
  j["grains"] = {{"source", g.kind == GrainSource::Kind::generate ? "generate"
                            : g.kind == GrainSource::Kind::file   ? "file"
                                                                  : "list"},
                 {"count", s.grains.size()}, {"density", g.density},
                 {"radius", {g.radius_min, g.radius_max}}, {"solid_fraction", g.solid_fraction},
                 {"file", g.file}, {"fixed", g.fixed}, {"max_initial_overlap", g.max_initial_overlap},
                 {"measured", describe_grading(s.grains.radius)}};
  if (g.grading) j["grains"]["grading"] = describe(*g.grading);
  const Material& m = s.material;
  j["material"] = {{"kn", m.kn}, {"kt", m.kt}, {"mu", m.mu}, {"restitution", m.restitution},
                   {"rolling_stiffness", m.rolling_stiffness}, {"rolling_friction", m.rolling_friction}};
  for (int w = 0; w < Box::kWalls; ++w) {
    const Wall& wall = s.box.walls[w];
    j["walls"][Box::name(w)] = {{"control", to_string(wall.control)}, {"position", wall.position},
                                {"target_stress", wall.target_stress}, {"inward_speed", wall.inward_speed},
                                {"velocity", wall.velocity}, {"ramp_acceleration", wall.acceleration}};
  }
  j["box"] = {{"reference_length", s.box.reference_length},
              {"length", {s.box.length(0), s.box.length(1), s.box.length(2)}}};
  j["walls"]["servo_gain"] = s.box.servo.gain;
  j["walls"]["servo_max_speed"] = s.box.servo.max_speed;
  j["walls"]["affine"] = s.box.affine;
  j["run"] = {{"dt", s.dt}, {"dt_crit", stable.dt_crit}, {"dt_over_dt_crit", s.dt / stable.dt_crit},
              {"dt_crit_contacts", stable_step(s.grains, s.material).dt_crit},
              {"stability_study", sc.stability_study}, {"steps", sc.steps},
              {"until", sc.until.name()}, {"axial_strain", sc.until.axial_strain}, {"skin", s.skin}, {"damping", sc.damping},
              {"equilibrium", {{"stress_tolerance", sc.equilibrium.stress_tolerance},
                               {"unbalanced", sc.equilibrium.unbalanced},
                               {"kinetic_ratio", sc.equilibrium.kinetic_ratio}}}};
  j["output"] = {{"interval", sc.output_interval}, {"checkpoint_interval", sc.checkpoint_interval},
                 {"snapshot_interval", sc.snapshot_interval}};
  j["limits"] = {{"overlap_warn", sc.overlap_warn}, {"overlap_stop", sc.overlap_stop},
                 {"energy_growth", sc.energy_growth}, {"check_interval", sc.check_interval}};
  return j;
}

nlohmann::json final_measures(const Simulation& s) {
  const Energies e = energies(s);
  const Coordination cn = coordination(s);
  std::vector<double> stresses;
  for (int w = 0; w < Box::kWalls; ++w) stresses.push_back(s.box.stress(w));
  // The box's strain rate from its walls' speeds (1/s, compression positive): a sample "at rest"
  // by its energies can still be creeping under servo walls.
  std::vector<double> rates;
  for (int a = 0; a < 3; ++a) rates.push_back(2.0 * s.box.stretch_speed(a) / s.box.length(a));
  nlohmann::json j = {{"kinetic_energy", e.kinetic}, {"elastic_energy", e.contact + e.wall},
                      {"unbalanced_force_ratio", unbalanced_force_ratio(s)},
                      {"coordination", cn.cn}, {"mechanical_coordination", cn.cn_mech},
                      {"wall_stress", stresses}, {"damping", s.damping},
                      {"box", {s.box.length(0), s.box.length(1), s.box.length(2)}},
                      {"strain_rate", rates}, {"volumetric_strain_rate", rates[0] + rates[1] + rates[2]},
                      {"mobilised_contacts", describe(mobilised_contacts(s))},
                      {"homogeneity", describe(homogeneity(s))}};
  if (find_pore_water(s)) {
    const PoreMeasures m = pore_measures(s);
    j["pore_water"] = {{"eps_v_cells", m.eps_v_cells}, {"u_b", m.u_b},
                       {"inverted_cells", m.inverted_cells}, {"e_pore", m.energy},
                       {"water", m.water}, {"drained", m.drained}, {"remeshes", m.remeshes}};
  }
  return j;
}

}  // namespace quicksand
