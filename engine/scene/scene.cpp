#include "engine/scene/scene.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>
#include <toml++/toml.h>

namespace quicksand {
namespace {

std::string where(const std::string& file, const toml::source_region& r) {
  return file + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column);
}

std::string shown(const toml::node& n) {
  std::ostringstream s;
  n.visit([&](auto&& v) { s << v; });
  return s.str();
}

// One table of the scene: typed reads with the file, line and full key in every error, and a
// check that the file holds no key the scene does not know (a typo must not pass silently).
class Section {
 public:
  Section(const toml::table* t, std::string name, const std::string& file)
      : table_(t), name_(std::move(name)), file_(file) {}

  bool present() const { return table_ != nullptr; }
  bool has(const std::string& key) {
    known_.insert(key);
    return table_ && table_->contains(key);
  }
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const {
    const toml::node* n = table_ ? table_->get(key) : nullptr;
    std::string msg = (n ? where(file_, n->source()) : file_) + ": key '" + full(key) +
                      "': expected " + expected;
    if (n) msg += ", got " + shown(*n);
    throw SceneError(msg);
  }
  std::string full(const std::string& key) const { return name_.empty() ? key : name_ + "." + key; }

  double number(const std::string& key, double fallback, const std::function<bool(double)>& ok,
                const std::string& expected) {
    if (!has(key)) return fallback;
    const toml::node& n = *table_->get(key);
    const auto v = n.is_number() ? n.value<double>() : std::nullopt;
    if (!v || !std::isfinite(*v) || !ok(*v)) fail(key, expected);
    return *v;
  }
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t min,
                       const std::string& expected) {
    if (!has(key)) return fallback;
    const auto v = table_->get(key)->value_exact<std::int64_t>();
    if (!v || *v < min) fail(key, expected);
    return *v;
  }
  bool boolean(const std::string& key, bool fallback) {
    if (!has(key)) return fallback;
    const auto v = table_->get(key)->value_exact<bool>();
    if (!v) fail(key, "true or false");
    return *v;
  }
  std::string text(const std::string& key, const std::string& fallback,
                   const std::set<std::string>& allowed = {}) {
    if (!has(key)) return fallback;
    const auto v = table_->get(key)->value_exact<std::string>();
    std::string choices;
    for (const auto& a : allowed) choices += (choices.empty() ? "" : ", ") + ("'" + a + "'");
    if (!v || (!allowed.empty() && !allowed.count(*v)))
      fail(key, allowed.empty() ? "a string" : "one of " + choices);
    return *v;
  }
  std::vector<double> numbers(const std::string& key, std::size_t size, const std::string& expected) {
    known_.insert(key);
    const toml::array* a = table_ ? table_->get_as<toml::array>(key) : nullptr;
    if (!a) fail(key, expected);
    std::vector<double> out;
    for (const toml::node& e : *a) {
      const auto v = e.is_number() ? e.value<double>() : std::nullopt;
      if (!v || !std::isfinite(*v)) fail(key, expected);
      out.push_back(*v);
    }
    if (size && out.size() != size) fail(key, expected);
    return out;
  }
  Vec3 vec3(const std::string& key) {
    const auto v = numbers(key, 3, "an array of three numbers [x, y, z] in m");
    return {v[0], v[1], v[2]};
  }
  Section sub(const std::string& key) {
    known_.insert(key);
    const toml::node* n = table_ ? table_->get(key) : nullptr;
    if (n && !n->is_table()) fail(key, "a table");
    return Section(n ? n->as_table() : nullptr, full(key), file_);
  }
  const toml::node* node(const std::string& key) {
    known_.insert(key);
    return table_ ? table_->get(key) : nullptr;
  }
  // Call last: any key not read above is a typo or a setting this version does not have.
  void finish() const {
    if (!table_) return;
    for (auto&& [k, v] : *table_) {
      if (known_.count(std::string(k.str()))) continue;
      std::string list;
      for (const auto& kk : known_) list += (list.empty() ? "" : ", ") + kk;
      throw SceneError(where(file_, k.source()) + ": unknown key '" + full(std::string(k.str())) +
                       "': expected one of " + list);
    }
  }

 private:
  const toml::table* table_;
  std::string name_;
  const std::string& file_;
  std::set<std::string> known_;
};

const auto positive = [](double v) { return v > 0.0; };
const auto non_negative = [](double v) { return v >= 0.0; };

// sieve = [[d, percent passing], ...]: diameters increasing, percentages non-decreasing from 0 to 100.
Grading read_sieve(Section& s) {
  const std::string expected = "[[d, percent passing], ...] by mass: at least two rows, diameters "
                               "(m) > 0 increasing, percentages from 0 to 100, never decreasing";
  const toml::node* n = s.node("sieve");
  const toml::array* rows = n ? n->as_array() : nullptr;
  if (!rows || rows->size() < 2) s.fail("sieve", expected);
  Grading g;
  for (const toml::node& e : *rows) {
    const toml::array* row = e.as_array();
    if (!row || row->size() != 2) s.fail("sieve", expected);
    const auto d = (*row)[0].value<double>(), pct = (*row)[1].value<double>();
    if (!d || !pct || !std::isfinite(*d) || !std::isfinite(*pct) || !(*d > 0.0) ||
        (!g.diameter.empty() && !(*d > g.diameter.back())) ||
        (!g.passing.empty() && *pct < 100.0 * g.passing.back()) || *pct < 0.0 || *pct > 100.0)
      s.fail("sieve", expected);
    g.diameter.push_back(*d);
    g.passing.push_back(*pct / 100.0);
  }
  if (g.passing.front() != 0.0 || g.passing.back() != 1.0) s.fail("sieve", expected);
  return g;
}

// The generator's sizes: exactly one of radius (uniform by number), sieve or lognormal (by mass).
void read_sizes(Section& s, GrainSource& g) {
  const int given = s.has("radius") + s.has("sieve") + s.has("lognormal");
  if (given != 1)
    s.fail("radius", "exactly one of 'radius' ([r_min, r_max], uniform by number), 'sieve' or "
                     "'lognormal' (a grading by mass), found " + std::to_string(given));
  if (s.has("radius")) {
    const auto r = s.numbers("radius", 2, "[r_min, r_max] with 0 < r_min <= r_max (m)");
    if (!(r[0] > 0.0 && r[0] <= r[1])) s.fail("radius", "[r_min, r_max] with 0 < r_min <= r_max (m)");
    g.radius_min = r[0];
    g.radius_max = r[1];
    return;
  }
  if (s.has("sieve")) {
    g.grading = read_sieve(s);
  } else {
    Section l = s.sub("lognormal");
    const double d50 = l.number("d50", 0.0, positive, "the median diameter by mass > 0 (m)");
    const double cu = l.number("cu", 0.0, [](double v) { return v > 1.0 && v <= 20.0; },
                               "a coefficient of uniformity D60 / D10 in (1, 20]");
    if (!(d50 > 0.0)) l.fail("d50", "the median diameter by mass > 0 (m)");
    if (!(cu > 1.0)) l.fail("cu", "a coefficient of uniformity D60 / D10 in (1, 20]");
    l.finish();
    g.grading = Grading::lognormal(d50, cu);
  }
  g.radius_min = 0.5 * g.grading->diameter.front();
  g.radius_max = 0.5 * g.grading->diameter.back();
}

void read_grains(Section s, Scene& scene) {
  GrainSource& g = scene.grains;
  if (!s.present()) throw SceneError(scene.path + ": missing table [grains]");
  g.density = s.number("density", 3000.0, positive, "a density > 0 (kg/m^3)");
  g.max_initial_overlap = s.number("max_initial_overlap", g.max_initial_overlap, non_negative,
                                   "a fraction of the smaller radius >= 0");
  const int sources = s.has("count") + s.has("file") + s.has("list");
  if (sources != 1)
    throw SceneError(scene.path + ": [grains] needs exactly one of 'count' (generator), 'file' or "
                     "'list', found " + std::to_string(sources));
  if (s.has("count")) {
    g.kind = GrainSource::Kind::generate;
    g.count = s.integer("count", 0, 1, "a grain count >= 1");
    read_sizes(s, g);
    if (s.has("solid_fraction"))
      g.solid_fraction = s.number("solid_fraction", 0.0, [](double v) { return v > 0 && v <= kMaxCloudFraction; },
                                  "a solid fraction in (0, 0.45] (a random cloud: placing grains at "
                                  "random jams near 0.43 for radii in a 1:2 range)");
  } else if (s.has("file")) {
    g.kind = GrainSource::Kind::file;
    g.file = s.text("file", "");
    // Relative to the scene file's folder, so a scene and its packing travel together.
    const auto slash = scene.path.find_last_of('/');
    if (!g.file.empty() && g.file[0] != '/' && slash != std::string::npos)
      g.file = scene.path.substr(0, slash + 1) + g.file;
    try {
      g.listed = read_packing(g.file).grains;
    } catch (const std::runtime_error& e) {
      s.fail("file", std::string("a readable packing file (") + e.what() + ")");
    }
  } else {
    g.kind = GrainSource::Kind::list;
    const toml::node* n = s.node("list");
    const toml::array* a = n ? n->as_array() : nullptr;
    const std::string expected = "an array of [x, y, z, r] arrays (m) with r > 0";
    if (!a || a->empty()) s.fail("list", expected);
    for (const toml::node& e : *a) {
      const toml::array* row = e.as_array();
      if (!row || row->size() != 4) s.fail("list", expected);
      double v[4];
      for (int k = 0; k < 4; ++k) {
        const auto x = (*row)[k].is_number() ? (*row)[k].value<double>() : std::nullopt;
        if (!x || !std::isfinite(*x)) s.fail("list", expected);
        v[k] = *x;
      }
      if (!(v[3] > 0.0))
        throw SceneError(where(scene.path, e.source()) + ": key 'grains.list': expected a radius > 0, got " + shown(e));
      g.listed.push_back({{v[0], v[1], v[2]}, v[3]});
    }
  }
  if (s.has("fixed")) {
    const toml::array* a = s.node("fixed")->as_array();
    const std::int64_t n = g.kind == GrainSource::Kind::generate ? g.count : static_cast<std::int64_t>(g.listed.size());
    const std::string expected = "an array of grain indices in [0, " + std::to_string(n) + ")";
    if (!a) s.fail("fixed", expected);
    for (const toml::node& e : *a) {
      const auto i = e.value_exact<std::int64_t>();
      if (!i || *i < 0 || *i >= n) s.fail("fixed", expected);
      g.fixed.push_back(*i);
    }
  }
  s.finish();
}

void read_material(Section s, Material& m) {
  m.kn = s.number("kn", m.kn, positive, "a normal stiffness > 0 (N/m)");
  m.kt = s.number("kt", m.kt, non_negative, "a tangential stiffness >= 0 (N/m)");
  m.mu = s.number("mu", m.mu, non_negative, "a friction coefficient >= 0");
  m.restitution = s.number("restitution", m.restitution, [](double e) { return e > 0 && e <= 1; },
                           "a restitution coefficient in (0, 1]");
  m.rolling_stiffness = s.number("rolling_stiffness", m.rolling_stiffness, non_negative,
                                 "beta >= 0 (rolling spring = beta kt; 0 switches rolling off)");
  m.rolling_friction = s.number("rolling_friction", m.rolling_friction, non_negative,
                                "eta >= 0 (rolling cap = eta mu |Fn|)");
  s.finish();
}

WallSpec read_wall(Section s) {
  WallSpec w;
  const std::string control =
      s.text("control", "fixed", {"fixed", "servo", "velocity", "constant_volume"});
  if (control == "constant_volume") w.control = WallControl::constant_volume;
  if (control == "servo") {
    w.control = WallControl::servo;
    if (!s.has("stress")) s.fail("stress", "a target stress for a servo wall (Pa)");
    w.stress = s.number("stress", 0.0, non_negative, "a target stress >= 0 (Pa, compression positive)");
  } else if (control == "velocity") {
    w.control = WallControl::velocity;
    const std::string expected = "exactly one of 'velocity' (m/s), 'strain_rate' (1/s) or "
                                 "'inertial_number' for a velocity-controlled wall";
    if (s.has("velocity") + s.has("strain_rate") + s.has("inertial_number") != 1)
      s.fail("velocity", expected);
    w.inward_speed = s.number("velocity", 0.0, [](double) { return true; },
                              "a speed (m/s, positive towards the sample)");
    w.strain_rate = s.number("strain_rate", 0.0, positive, "a strain rate > 0 (1/s, compression)");
    w.inertial_number = s.number("inertial_number", 0.0, positive, "an inertial number > 0");
    w.ramp_strain = s.number("ramp_strain", 0.0, non_negative,
                             "a strain >= 0 over which the speed ramps up (0: no ramp)");
    if (w.ramp_strain > 0.0 && w.strain_rate == 0.0 && w.inertial_number == 0.0)
      s.fail("ramp_strain", "a ramp only with 'strain_rate' or 'inertial_number'");
  }
  s.finish();
  return w;
}

void read_walls(Section s, Scene& scene) {
  // Keys by wall name; "x" sets both x walls, "all" all six; the most specific key wins.
  auto apply = [&](const std::string& key, int first, int last) {
    if (!s.has(key)) return;
    const WallSpec w = read_wall(s.sub(key));
    for (int k = first; k <= last; ++k) scene.walls[k] = w;
  };
  apply("all", 0, 5);
  for (int a = 0; a < 3; ++a) apply(std::string(1, "xyz"[a]), 2 * a, 2 * a + 1);
  for (int k = 0; k < kWalls; ++k) apply(Box::name(k), k, k);
  for (int a = 0; a < 3; ++a) {
    const bool low = scene.walls[2 * a].control == WallControl::constant_volume;
    if (low != (scene.walls[2 * a + 1].control == WallControl::constant_volume))
      s.fail(Box::name(low ? 2 * a + 1 : 2 * a),
             std::string("control = \"constant_volume\" here too: it moves both walls of an axis (") +
                 "xyz"[a] + " has it on one wall only)");
  }
  scene.servo.gain = s.number("servo_gain", scene.servo.gain, [](double v) { return v > 0 && v < 2; },
                              "a servo gain in (0, 2) (0.5 is critically safe)");
  scene.servo.max_speed = s.number("servo_max_speed", 0.0, non_negative,
                                   "a speed cap >= 0 (m/s; 0: that of an inertial number 5e-3)");
  scene.affine = s.boolean("affine", false);
  s.finish();
}

void read_equilibrium(Section eq, EquilibriumCriteria& c) {
  auto fraction = [](double v) { return v > 0 && v < 1; };
  c.stress_tolerance = eq.number("stress_tolerance", c.stress_tolerance, fraction, "a fraction in (0, 1)");
  c.unbalanced = eq.number("unbalanced", c.unbalanced, fraction, "a ratio in (0, 1)");
  c.kinetic_ratio = eq.number("kinetic_ratio", c.kinetic_ratio, fraction, "a ratio in (0, 1)");
  eq.finish();
}

double read_damping(Section& s) {
  return s.number("damping", 0.0, non_negative,
                  "a background damping rate >= 0 (1/s; 0: none, the paper's model)");
}

// A triaxial scene's stages say how long they run: its [run] has only the integrator's settings.
void read_run(Section s, Scene& scene) {
  if (s.has("dt")) scene.dt = s.number("dt", 0.0, positive, "a time step > 0 (s)");
  scene.dt_safety = s.number("dt_safety", scene.dt_safety, [](double v) { return v > 0; },
                             "a fraction of the stability limit dt_crit > 0");
  scene.stability_study = s.boolean("stability_study", false);
  if (!scene.stability_study && scene.dt_safety > 1.0)
    s.fail("dt_safety", "at most 1 (dt_crit is the stability limit) unless stability_study = true");
  scene.skin = s.number("skin", 0.0, non_negative, "a neighbour-list skin >= 0 (m; 0: 0.1 R_min)");
  if (scene.triaxial) {
    if (s.has("damping"))
      s.fail("damping", "no damping in a triaxial scene's [run]: [compression] damping settles the "
                        "sample, and the shear is never damped");
    for (const char* key : {"steps", "until", "equilibrium", "axial_strain"})
      if (s.has(key)) s.fail(key, "no stop condition in [run]: a triaxial scene's [compression] and "
                                  "[shear] set their own");
    s.finish();
    return;
  }
  scene.damping = read_damping(s);
  scene.steps = s.integer("steps", 0, 1, "a number of steps >= 1");
  if (!s.has("steps")) s.fail("steps", "the number of steps to run (the most, with 'until')");
  const std::string until = s.text("until", "steps", {"steps", "equilibrium", "axial_strain"});
  if (until == "equilibrium") scene.until.kind = StopCondition::Kind::equilibrium;
  read_equilibrium(s.sub("equilibrium"), scene.equilibrium);
  if (until == "axial_strain") {
    if (!s.has("axial_strain")) s.fail("axial_strain", "the axial strain to stop at, with until = 'axial_strain'");
    scene.until.kind = StopCondition::Kind::axial_strain;
    scene.until.axial_strain = s.number("axial_strain", 0.0, [](double v) { return v > 0 && v < 1; },
                                        "an axial strain in (0, 1)");
  } else if (s.has("axial_strain")) {
    s.fail("axial_strain", "until = 'axial_strain' to stop at an axial strain");
  }
  s.finish();
}

void read_compression(Section s, TriaxialSpec& t) {
  t.compression_mu = s.number("mu", 0.0, non_negative, "mu0 >= 0, the friction while compressing");
  t.stress = s.number("stress", t.stress, positive,
                      "a total stress > 0 (Pa) to compress to, then the confining stress of the shear");
  t.compression_steps = s.integer("steps", 0, 1, "a number of steps >= 1 (the most)");
  if (!s.has("steps")) s.fail("steps", "the most steps the compression may take to come to rest");
  read_equilibrium(s.sub("equilibrium"), t.equilibrium);
  t.compression_interval = s.integer("interval", 0, 1, "a number of steps >= 1 between series rows");
  t.compression_damping = read_damping(s);
  t.affine_compression = s.text("method", "affine", {"affine", "walls"}) == "affine";
  s.finish();
}

constexpr const char* kMonotonicKeys[] = {"inertial_number", "strain_rate", "axial_strain", "ramp_strain"};
constexpr const char* kCyclicKeys[] = {"control", "csr", "strain_amplitude", "frequency", "cycles",
                                       "liquefied_below", "double_amplitude"};

CyclicSpec read_cyclic(Section& s) {
  for (const char* key : kMonotonicKeys)
    if (s.has(key)) s.fail(key, "no monotonic loading key with mode = 'cyclic' (the cycle sets the axial walls)");
  CyclicSpec c;
  const bool strain = s.text("control", "stress", {"stress", "strain"}) == "strain";
  c.control = strain ? AxialCycle::Control::strain : AxialCycle::Control::stress;
  const char* amplitude = strain ? "strain_amplitude" : "csr";
  const char* other = strain ? "csr" : "strain_amplitude";
  if (s.has(other)) s.fail(other, std::string("'") + amplitude + "' with control = '" + (strain ? "strain" : "stress") + "'");
  if (!s.has(amplitude))
    s.fail(amplitude, strain ? "the axial strain's amplitude of a strain-controlled cycle"
                             : "the cyclic stress ratio q_amplitude / (2 sigma'_c) of a stress-controlled cycle");
  const auto below_half = [](double v) { return v > 0 && v < 0.5; };
  if (strain) c.strain_amplitude = s.number("strain_amplitude", 0.0, below_half, "an axial strain in (0, 0.5)");
  else c.csr = s.number("csr", 0.0, below_half, "a ratio in (0, 0.5) (sigma_z stays compressive)");
  if (!s.has("frequency")) s.fail("frequency", "the cycle's frequency (Hz)");
  c.frequency = s.number("frequency", 0.0, positive, "a frequency > 0 (Hz)");
  c.cycles = s.number("cycles", c.cycles, positive, "a number of cycles > 0 (the most)");
  c.liquefied_below = s.number("liquefied_below", c.liquefied_below, [](double v) { return v > 0 && v < 1; },
                               "a fraction of sigma'_c in (0, 1)");
  c.double_amplitude = s.number("double_amplitude", c.double_amplitude, positive, "an axial strain range > 0");
  return c;
}

void read_shear(Section s, TriaxialSpec& t) {
  if (s.text("mode", "monotonic", {"monotonic", "cyclic"}) == "cyclic") {
    t.cyclic = read_cyclic(s);
    t.shear_steps = s.integer("steps", 0, 1, "a number of steps >= 1 (the most)");
    t.constant_volume = s.text("lateral", "servo", {"servo", "constant_volume"}) == "constant_volume";
    s.finish();
    return;
  }
  for (const char* key : kCyclicKeys)
    if (s.has(key)) s.fail(key, "mode = 'cyclic' for a cyclic key");
  if (s.has("strain_rate") && s.has("inertial_number"))
    s.fail("strain_rate", "either 'strain_rate' or 'inertial_number', not both");
  t.inertial_number = s.number("inertial_number", t.inertial_number, positive, "an inertial number > 0");
  t.strain_rate = s.number("strain_rate", 0.0, positive, "an axial strain rate > 0 (1/s)");
  t.axial_strain = s.number("axial_strain", t.axial_strain, [](double v) { return v > 0 && v < 1; },
                            "an axial strain in (0, 1) to shear to");
  t.ramp_strain = s.number("ramp_strain", t.ramp_strain, non_negative, "a strain >= 0 (0: no ramp)");
  t.shear_steps = s.integer("steps", 0, 1, "a number of steps >= 1 (the most)");
  t.constant_volume = s.text("lateral", "servo", {"servo", "constant_volume"}) == "constant_volume";
  s.finish();
}

void read_output(Section s, Scene& scene) {
  scene.output_interval = s.integer("interval", 0, 1, "a number of steps >= 1");
  scene.checkpoint_interval = s.integer("checkpoint_interval", 0, 1, "a number of steps >= 1");
  scene.snapshot_interval =
      s.integer("snapshot_interval", 0, 0, "a number of steps >= 0 (0: a snapshot at the end only)");
  s.finish();
}

void read_limits(Section s, Scene& scene) {
  scene.overlap_warn = s.number("overlap_warn", scene.overlap_warn, positive, "a fraction of the radius > 0");
  scene.overlap_stop = s.number("overlap_stop", scene.overlap_stop, positive, "a fraction of the radius > 0");
  if (scene.overlap_warn > scene.overlap_stop) s.fail("overlap_warn", "at most overlap_stop");
  scene.energy_growth = s.number("energy_growth", scene.energy_growth, [](double v) { return v > 1; }, "a factor > 1");
  scene.check_interval = s.integer("check_interval", scene.check_interval, 1, "a number of steps >= 1");
  s.finish();
}

// The water's flow (PoreWaterSpec): its conductivity and the walls it drains through.
void read_drainage(Section& s, PoreWaterSpec& w) {
  w.hydraulic_conductivity = s.number("hydraulic_conductivity", 0.0, non_negative,
                                      "a hydraulic conductivity >= 0 (m/s; 0: undrained parts)");
  if (w.hydraulic_conductivity > 0.0 && !(w.kw > 0.0))
    s.fail("hydraulic_conductivity", "0 with kw = 0 (water without a bulk modulus has no pressure to flow by)");
  const toml::node* drained = s.node("drained");
  if (!drained) return;
  const std::string walls =
      "an array of wall names (x_min, x_max, y_min, y_max, z_min, z_max), drained at u = 0, or a table "
      "of them with each one's pressure in Pa (e.g. { z_min = 2.0e3, z_max = 0.0 })";
  auto wall_named = [&](std::string_view name) {
    for (int k = 0; k < kWalls; ++k)
      if (name == Box::name(k)) return k;
    s.fail("drained", walls);
  };
  if (const toml::array* names = drained->as_array()) {
    for (const toml::node& n : *names) {
      const auto name = n.value_exact<std::string>();
      if (!name) s.fail("drained", walls);
      w.drained_walls |= static_cast<std::uint8_t>(1u << wall_named(*name));
    }
  } else if (const toml::table* given = drained->as_table()) {
    for (const auto& [name, value] : *given) {
      const int wall = wall_named(name.str());
      const auto pressure = value.value<double>();
      if (!pressure || !std::isfinite(*pressure))
        s.fail("drained", "a pressure in Pa for '" + std::string(name.str()) + "' (" + walls + ")");
      w.drained_walls |= static_cast<std::uint8_t>(1u << wall);
      w.drain_pressure[static_cast<std::size_t>(wall)] = *pressure;
    }
  } else {
    s.fail("drained", walls);
  }
  if (w.drained_walls && !(w.hydraulic_conductivity > 0.0))
    s.fail("drained", "no drained walls while hydraulic_conductivity is 0 (nothing flows)");
  if (w.drained_walls && w.boundary_layer)
    s.fail("drained", "boundary_layer = false beside it: the boundary layer is one part along every "
                      "wall and would drain the whole hull through a drained wall");
}

void read_pore_water(Section s, Scene& scene) {
  if (!s.present()) return;
  PoreWaterSpec w;
  w.kw = s.number("kw", w.kw, non_negative,
                  "a bulk modulus of the water >= 0 (Pa; 0: drained-like)");
  w.cells_per_part = s.number("cells_per_part", w.cells_per_part, [](double v) { return v >= 1.0; },
                              "a mean number of cells per part >= 1 (Nc)");
  const std::int64_t seed = s.integer("seed", w.seed, 0, "a METIS seed in [0, 2147483647]");
  if (seed > std::numeric_limits<int>::max()) s.fail("seed", "a METIS seed in [0, 2147483647]");
  w.seed = static_cast<int>(seed);
  w.boundary_layer = s.boolean("boundary_layer", w.boundary_layer);
  w.wall_cells_in_layer = s.text("wall_cells", "parts", {"parts", "layer"}) == "layer";
  if (w.wall_cells_in_layer && !w.boundary_layer)
    s.fail("wall_cells", "'parts' with boundary_layer = false (the wall cells' water goes to the layer)");
  read_drainage(s, w);
  // The mesh is built at the start of the run; remesh_inverted rebuilds it later (PoreWaterSpec).
  s.text("build", "start", {"start"});
  if (s.has("remesh_inverted"))
    w.remesh_inverted = s.number("remesh_inverted", 0.0, [](double v) { return v >= 0.0 && v <= 1.0; },
                                 "a fraction of the cells in [0, 1]: remesh once more of them than that "
                                 "have turned inside out (1: never)");
  s.finish();
  scene.pore_water = w;
}

}  // namespace

const char* StopCondition::name() const {
  switch (kind) {
    case Kind::equilibrium: return "equilibrium";
    case Kind::axial_strain: return "axial_strain";
    case Kind::liquefaction: return "liquefaction";
    case Kind::steps: break;
  }
  return "steps";
}

Scene parse_scene(const std::string& text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw SceneError(where(path, e.source()) + ": not valid TOML: " + std::string(e.description()));
  }
  Scene scene;
  scene.path = path;
  Section top(&root, "", path);
  const std::int64_t seed = top.integer("seed", 1, 0, "a seed >= 0");
  scene.seed = static_cast<std::uint64_t>(seed);
  read_grains(top.sub("grains"), scene);
  read_material(top.sub("material"), scene.material);
  Section box = top.sub("box");
  if (box.has("min") || box.has("max")) {
    scene.box_min = box.vec3("min");
    scene.box_max = box.vec3("max");
  } else if (box.has("size")) {
    scene.box_min = Vec3{};
    scene.box_max = box.vec3("size");
  }
  if (scene.box_min)
    for (int a = 0; a < 3; ++a)
      if (!((*scene.box_max)[a] > (*scene.box_min)[a]))
        box.fail(box.has("size") ? "size" : "max", "a box with max > min on every axis");
  box.finish();
  if (scene.grains.kind == GrainSource::Kind::file && !scene.box_min) {
    const auto file = read_packing(scene.grains.file);
    if (file.box) {
      scene.box_min = Vec3{};
      scene.box_max = *file.box;
    }
  }
  if (!scene.box_min && scene.grains.kind != GrainSource::Kind::generate)
    throw SceneError(path + ": missing [box] size (or min and max): listed grains need their box");
  if (scene.grains.kind == GrainSource::Kind::generate && !scene.box_min &&
      scene.grains.solid_fraction == 0.0)
    throw SceneError(path + ": [grains] needs 'solid_fraction' or a [box] to place generated grains in");
  if (root.contains("compression") || root.contains("shear")) {
    if (!root.contains("compression") || !root.contains("shear"))
      throw SceneError(path + ": a triaxial scene needs both [compression] and [shear]");
    Section walls = top.sub("walls");
    if (walls.present())
      throw SceneError(path + ": a triaxial scene sets its walls through [compression] and [shear]: "
                       "expected no [walls] table");
    TriaxialSpec& t = scene.triaxial.emplace();
    read_compression(top.sub("compression"), t);
    read_shear(top.sub("shear"), t);
  } else {
    read_walls(top.sub("walls"), scene);
    if (!root.contains("run")) throw SceneError(path + ": missing table [run] (at least 'steps')");
  }
  read_run(top.sub("run"), scene);
  read_output(top.sub("output"), scene);
  read_limits(top.sub("limits"), scene);
  read_pore_water(top.sub("pore_water"), scene);
  if (scene.triaxial && scene.triaxial->constant_volume && scene.pore_water)
    throw SceneError(path + ": [shear] lateral = \"constant_volume\" keeps the sample's volume "
                     "itself (the undrained shortcut, no water): expected no [pore_water] table, or "
                     "lateral = \"servo\" with it");
  top.finish();
  return scene;
}

Scene load_scene(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot open the scene file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), path);
}

}  // namespace quicksand
