// quicksand.Scene: a scene file, a TOML text or a dict of the same tables, read by the engine's own
// parser (so a dict gets the same checks and messages as a file).
#include <optional>
#include <sstream>

#include <pybind11/stl.h>

#include <toml++/toml.h>

#include "engine/protocol/triaxial.hpp"
#include "engine/scene/scene.hpp"
#include "python/bindings.hpp"

namespace py = pybind11;

namespace quicksand::python {

namespace {

constexpr const char* kDictName = "<scene dict>";

toml::array to_toml_array(const py::handle& list, const std::string& key);
toml::table to_toml_table(const py::dict& dict, const std::string& prefix);

// One value of the dict as TOML; `key` (dotted, from the top) names it in the error.
template <class Insert>
void add_value(const py::handle& v, const std::string& key, Insert&& insert) {
  if (py::isinstance<py::bool_>(v)) insert(v.cast<bool>());
  else if (py::isinstance<py::int_>(v)) insert(v.cast<std::int64_t>());
  else if (py::isinstance<py::float_>(v)) insert(v.cast<double>());
  else if (py::isinstance<py::str>(v)) insert(v.cast<std::string>());
  else if (py::isinstance<py::dict>(v)) insert(to_toml_table(v.cast<py::dict>(), key + "."));
  else if (py::hasattr(v, "tolist")) add_value(v.attr("tolist")(), key, insert);  // NumPy scalars and arrays
  else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) insert(to_toml_array(v, key));
  else
    throw SceneError(std::string(kDictName) + ": key '" + key + "': expected a bool, number, string, " +
                     "list or dict, got " + py::str(py::type::of(v)).cast<std::string>());
}

toml::array to_toml_array(const py::handle& list, const std::string& key) {
  toml::array a;
  std::size_t k = 0;
  for (const py::handle& item : list)
    add_value(item, key + "[" + std::to_string(k++) + "]", [&](auto&& x) { a.push_back(std::forward<decltype(x)>(x)); });
  return a;
}

toml::table to_toml_table(const py::dict& dict, const std::string& prefix) {
  toml::table t;
  for (const auto& [k, v] : dict) {
    if (!py::isinstance<py::str>(k))
      throw SceneError(std::string(kDictName) + ": expected string keys, got " + py::repr(k).cast<std::string>() +
                       (prefix.empty() ? "" : " in '" + prefix.substr(0, prefix.size() - 1) + "'"));
    const std::string key = k.cast<std::string>();
    add_value(v, prefix + key, [&](auto&& x) { t.insert_or_assign(key, std::forward<decltype(x)>(x)); });
  }
  return t;
}

std::string toml_text(const py::dict& dict) {
  std::ostringstream text;
  text << to_toml_table(dict, "");
  return text.str();
}

}  // namespace

void bind_scene(py::module_& m) {
  py::class_<Scene>(m, "Scene", "A scene (docs/scenes.md), checked as `quicksand check` checks it")
      .def(py::init(&load_scene), py::arg("path"), "Reads a scene file (SceneError names the file, line and key)")
      .def_static("from_toml", &parse_scene, py::arg("text"), py::arg("name") = "<scene text>",
                  "A scene from TOML text; `name` stands for the file in messages")
      .def_static("from_dict", [](const py::dict& d) { return parse_scene(toml_text(d), kDictName); },
                  py::arg("tables"),
                  "A scene from a dict of the scene file's tables, e.g. {'grains': {...}, 'run': {...}}")
      .def_static("toml", &toml_text, py::arg("tables"), "The TOML text Scene.from_dict reads")
      .def_readonly("path", &Scene::path, "The file it came from")
      .def_readwrite("seed", &Scene::seed, "The seed of the generated grains (as `quicksand run --seed`)")
      .def_property_readonly("triaxial", [](const Scene& s) { return s.triaxial.has_value(); },
                             "Whether it is a triaxial scene ([compression] and [shear])")
      .def_property_readonly("confining_stress", [](const Scene& s) -> std::optional<double> {
             if (!s.triaxial) return std::nullopt;
             return s.triaxial->stress;
           }, "A triaxial scene's confining stress sigma_c (Pa), else None")
      .def_property_readonly("has_pore_water", [](const Scene& s) { return s.pore_water.has_value(); })
      .def_readonly("steps", &Scene::steps, "[run] steps (the most, with an `until`)")
      .def("stages", [](const Scene& s) {
             if (!s.triaxial) throw SceneError(s.path + ": stages(): expected a triaxial scene ([compression] and [shear])");
             StageScenes st = stage_scenes(s);
             return py::make_tuple(st.compression, st.shear);
           },
           "A triaxial scene's two plain scenes (compression, shear), as `quicksand run` runs them")
      .def("__repr__", [](const Scene& s) {
        return "<quicksand.Scene " + s.path + (s.triaxial ? " (triaxial)" : "") + ">";
      });
}

}  // namespace quicksand::python
