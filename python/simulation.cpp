// quicksand.Simulation: a state made from a scene or read from a checkpoint, stepped with the GIL
// released, its grains as NumPy arrays (views into the engine's own vectors where it owns the
// state, copies where a run lends it to a callback), its walls, contacts and pore cells.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <csignal>

#include "engine/core/contact_records.hpp"
#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/saved_state.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/scene/scene_setup.hpp"
#include "python/bindings.hpp"
#include "python/interrupt.hpp"
#include "python/state.hpp"

namespace py = pybind11;

namespace quicksand::python {

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are viewed as (n, 3) doubles");

using StatePtr = std::shared_ptr<State>;

// An (n, 3) array over a vector of Vec3: a view kept alive by `owner` where the state is owned,
// else a copy.
py::array vec3_array(const StatePtr& st, std::vector<Vec3>& v) {
  const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(v.size()), 3};
  const std::vector<py::ssize_t> strides{sizeof(Vec3), sizeof(double)};
  auto* data = reinterpret_cast<double*>(v.data());
  if (st->owned()) return py::array_t<double>(shape, strides, data, py::cast(st));
  return py::array_t<double>(shape, strides, data);
}

template <class T>
py::array scalar_array(const StatePtr& st, std::vector<T>& v, bool writeable) {
  py::array_t<T> a = st->owned() ? py::array_t<T>(v.size(), v.data(), py::cast(st))
                                 : py::array_t<T>(v.size(), v.data());
  if (!writeable) a.attr("setflags")(py::arg("write") = false);
  return a;
}

template <class T, class Get>
py::array_t<T> column(std::size_t n, Get&& get) {
  py::array_t<T> a(n);
  auto out = a.template mutable_unchecked<1>();
  for (std::size_t k = 0; k < n; ++k) out(k) = get(k);
  return a;
}

template <class Get>
py::array_t<double> vec3_column(std::size_t n, Get&& get) {
  py::array_t<double> a({static_cast<py::ssize_t>(n), py::ssize_t{3}});
  auto out = a.mutable_unchecked<2>();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 v = get(k);
    out(k, 0) = v.x;
    out(k, 1) = v.y;
    out(k, 2) = v.z;
  }
  return a;
}

py::dict contacts_of(const Simulation& s) {
  const std::vector<ContactRecord> r = contact_records(s);
  const std::size_t n = r.size();
  py::dict d;
  d["i"] = column<std::int32_t>(n, [&](std::size_t k) { return r[k].i; });
  d["j"] = column<std::int32_t>(n, [&](std::size_t k) { return r[k].j; });
  d["id_i"] = column<std::int64_t>(n, [&](std::size_t k) { return r[k].id_i; });
  d["id_j"] = column<std::int64_t>(n, [&](std::size_t k) { return r[k].id_j; });
  d["wall"] = column<std::int32_t>(n, [&](std::size_t k) { return r[k].wall; });
  d["contact_point"] = vec3_column(n, [&](std::size_t k) { return r[k].contact_point; });
  d["branch"] = vec3_column(n, [&](std::size_t k) { return r[k].branch; });
  d["normal_force"] = vec3_column(n, [&](std::size_t k) { return r[k].normal_force; });
  d["tangential_force"] = vec3_column(n, [&](std::size_t k) { return r[k].tangential_force; });
  d["viscous_force"] = vec3_column(n, [&](std::size_t k) { return r[k].viscous_force; });
  d["overlap"] = column<double>(n, [&](std::size_t k) { return r[k].overlap; });
  d["sliding"] = column<bool>(n, [&](std::size_t k) { return r[k].sliding; });
  return d;
}

py::object pore_of(const Simulation& s) {
  const PoreWaterTerm* term = find_pore_water(s);
  if (!term) return py::none();
  const std::vector<PoreCellRecord> r = pore_records(s);
  const pore::PoreConstraint& c = term->constraint();
  const std::size_t n = r.size();
  py::array_t<std::int32_t> corners({static_cast<py::ssize_t>(n), py::ssize_t{4}});
  auto out = corners.mutable_unchecked<2>();
  for (std::size_t k = 0; k < n; ++k)
    for (int v = 0; v < 4; ++v) out(k, v) = r[k].grains[v];
  const auto parts = static_cast<std::size_t>(c.n_parts());
  py::dict d;
  d["cells"] = corners;
  d["partition"] = column<std::int32_t>(n, [&](std::size_t k) { return r[k].partition; });
  d["cell_pressure"] = column<double>(n, [&](std::size_t k) { return r[k].pore_pressure; });
  d["cell_volume"] = column<double>(n, [&](std::size_t k) { return r[k].volume; });
  d["cell_reference_volume"] = column<double>(n, [&](std::size_t k) { return r[k].reference_volume; });
  d["cell_volumetric_strain"] = column<double>(n, [&](std::size_t k) { return r[k].volumetric_strain; });
  d["part_pressure"] = column<double>(parts, [&](std::size_t p) { return c.part_pressure(static_cast<std::int32_t>(p)); });
  d["part_volume"] = column<double>(parts, [&](std::size_t p) { return c.part_volume(static_cast<std::int32_t>(p)); });
  d["part_reference_volume"] =
      column<double>(parts, [&](std::size_t p) { return c.part_reference_volume(static_cast<std::int32_t>(p)); });
  d["part_water"] = column<double>(parts, [&](std::size_t p) { return c.water(static_cast<std::int32_t>(p)); });
  d["part_inflow"] = column<double>(parts, [&](std::size_t p) { return c.inflow(static_cast<std::int32_t>(p)); });
  d["drained"] = c.drained_water();
  d["remeshes"] = term->remeshes();
  d["kw"] = c.kw();
  if (c.has_boundary_layer())
    d["layer"] = py::dict(py::arg("pressure") = c.layer_pressure(), py::arg("volume") = c.layer_volume(),
                          py::arg("reference_volume") = c.layer_reference_volume());
  return d;
}

StatePtr from_scene(const Scene& scene) {
  if (scene.triaxial)
    throw SceneError(scene.path + ": a triaxial scene runs in two stages: Simulation(scene.stages()[0]) "
                     "is its compression's start, quicksand.run(scene, DIR) runs both");
  auto sim = std::make_unique<Simulation>();
  Rng rng(scene.seed);
  {
    py::gil_scoped_release release;
    set_up(scene, rng, *sim);
  }
  return std::make_shared<State>(std::move(sim), rng);
}

StatePtr from_checkpoint(const std::string& path) {
  auto sim = std::make_unique<Simulation>();
  Rng rng;
  {
    py::gil_scoped_release release;
    const SavedState saved = read_checkpoint(path);
    restore_with_pore_water(*sim, saved);
    rng.set_state(saved.rng_state);
  }
  return std::make_shared<State>(std::move(sim), rng);
}

// Steps until n are done or Ctrl-C (then KeyboardInterrupt, the state at a whole step).
void advance(const StatePtr& st, std::int64_t n) {
  if (n < 0) throw py::value_error("step: expected a number of steps >= 0, got " + std::to_string(n));
  Simulation& s = st->get();
  Interrupt interrupt;
  {
    py::gil_scoped_release release;
    // A lent simulation follows its run's choice of threads (its threaded_from, as the run left it).
    for (std::int64_t k = 0; k < n && !interrupt.requested(); ++k)
      if (st->owned()) st->team().advance(s); else s.advance();
  }
  interrupt.raise_if_requested();
}

// One wall of a Simulation, read and set through its state (so a lent state's walls are refused
// after the loan too).
struct WallRef {
  StatePtr state;
  int index;
  Wall& wall() const { return state->get().box.walls[static_cast<std::size_t>(index)]; }
};

WallControl control_named(const std::string& name) {
  for (WallControl c : {WallControl::fixed, WallControl::velocity, WallControl::servo, WallControl::constant_volume})
    if (to_string(c) == name) return c;
  throw py::value_error("Wall.control: expected fixed, velocity, servo or constant_volume, got '" + name + "'");
}

void bind_wall(py::module_& m) {
  py::class_<WallRef>(m, "Wall", "One of the six walls (0 x_min, 1 x_max, ..., 5 z_max)")
      .def_readonly("index", &WallRef::index)
      .def_property_readonly("name", [](const WallRef& w) { return std::string(Box::name(w.index)); })
      .def_property("control", [](const WallRef& w) { return to_string(w.wall().control); },
                    [](const WallRef& w, const std::string& c) { w.wall().control = control_named(c); },
                    "fixed, velocity, servo or constant_volume")
      .def_property_readonly("position", [](const WallRef& w) { return w.wall().position; }, "m, on its axis")
      .def_property_readonly("inward_speed", [](const WallRef& w) { return w.wall().inward_speed; }, "m/s, now")
      .def_property("velocity", [](const WallRef& w) { return w.wall().velocity; },
                    [](const WallRef& w, double v) { w.wall().velocity = v; },
                    "m/s inwards: a velocity wall's speed (reached along its ramp)")
      .def_property("target_stress", [](const WallRef& w) { return w.wall().target_stress; },
                    [](const WallRef& w, double v) { w.wall().target_stress = v; },
                    "Pa, compression positive: a servo wall's target")
      .def_property_readonly("force", [](const WallRef& w) { return w.wall().force; }, "N, outward, last evaluation")
      .def_property_readonly("stress", [](const WallRef& w) { return w.state->get().box.stress(w.index); },
                             "Pa: force over the wall's area")
      .def_property_readonly("contacts", [](const WallRef& w) { return w.wall().contacts; });
}

}  // namespace

void bind_simulation(py::module_& m) {
  bind_wall(m);
  py::class_<State, StatePtr>(m, "Simulation",
                              "A state of the engine: from a plain scene (set up as `quicksand run` "
                              "sets it up) or a checkpoint (Simulation.load)")
      .def(py::init(&from_scene), py::arg("scene"))
      .def_static("load", &from_checkpoint, py::arg("path"),
                  "The state of a checkpoint.h5 exactly as it was saved, its pore water included")
      .def("save", [](const StatePtr& st, const std::string& path) {
             const SavedState saved = capture(st->get(), st->rng().state());
             py::gil_scoped_release release;
             write_checkpoint(path, saved);
           }, py::arg("path"), "Writes a checkpoint.h5 (`quicksand measure` and --restart read it)")
      .def("step", &advance, py::arg("n") = 1,
           "Advances n steps with the GIL released (no blow-up guard: quicksand.run has it)")
      .def("relist", [](const StatePtr& st) { st->get().relist(); },
           "Lists the contacts again and evaluates the forces (after moving grains by hand)")
      .def("__len__", [](const StatePtr& st) { return st->get().grains.size(); })
      .def_property_readonly("owned", &State::owned,
                             "False for a state a run lends its callback: its arrays are copies")
      .def_property_readonly("step_count", [](const StatePtr& st) { return st->get().step; })
      .def_property_readonly("time", [](const StatePtr& st) { return st->get().time; }, "s")
      .def_property_readonly("dt", [](const StatePtr& st) { return st->get().dt; }, "s")
      .def_property_readonly("ids", [](const StatePtr& st) { return scalar_array(st, st->get().grains.id, false); })
      .def_property_readonly("radii", [](const StatePtr& st) { return scalar_array(st, st->get().grains.radius, false); })
      .def_property_readonly("inv_masses", [](const StatePtr& st) { return scalar_array(st, st->get().grains.inv_mass, false); })
      .def_property_readonly("positions", [](const StatePtr& st) { return vec3_array(st, st->get().grains.position); })
      .def_property_readonly("velocities", [](const StatePtr& st) { return vec3_array(st, st->get().grains.velocity); })
      .def_property_readonly("angular_velocities",
                             [](const StatePtr& st) { return vec3_array(st, st->get().grains.angular_velocity); })
      .def_property_readonly("forces", [](const StatePtr& st) { return vec3_array(st, st->get().grains.force); })
      .def_property_readonly("torques", [](const StatePtr& st) { return vec3_array(st, st->get().grains.torque); })
      .def_property_readonly("walls", [](const StatePtr& st) {
        py::list walls;
        for (int w = 0; w < kWalls; ++w) walls.append(WallRef{st, w});
        return walls;
      })
      .def_property_readonly("box_lengths", [](const StatePtr& st) {
        const Box& b = st->get().box;
        return std::array<double, 3>{b.length(0), b.length(1), b.length(2)};
      }, "m")
      .def_property_readonly("reference_lengths", [](const StatePtr& st) { return st->get().box.reference_length; },
                             "m: the stage's start, which strains are measured from")
      .def("contacts", [](const StatePtr& st) { return contacts_of(st->get()); },
           "Every contact (grain pairs, then wall contacts) as a dict of arrays (copies)")
      .def("pore", [](const StatePtr& st) { return pore_of(st->get()); },
           "The pore cells and parts as a dict of arrays (copies); None in a dry state");
}

}  // namespace quicksand::python
