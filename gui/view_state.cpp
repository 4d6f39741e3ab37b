#include "gui/view_state.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "render/frame.hpp"

namespace quicksand::gui {
namespace {

using nlohmann::json;

struct Reader {
  const std::filesystem::path& file;
  const json& root;

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const {
    throw ViewStateError(file.string() + ": key '" + key + "': expected " + expected);
  }
  const json* find(const std::string& key) const {
    const json::json_pointer at("/" + key);
    return root.contains(at) ? &root.at(at) : nullptr;
  }
  double number(const json& v, const std::string& key) const {
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(key, "a finite number");
    return v.get<double>();
  }
  std::array<double, 3> vector(const std::string& key) const {
    const json* v = find(key);
    if (!v || !v->is_array() || v->size() != 3) fail(key, "three numbers");
    return {number((*v)[0], key), number((*v)[1], key), number((*v)[2], key)};
  }
};

ViewState parse(const std::filesystem::path& file, const json& root) {
  const Reader r{file, root};
  ViewState s;
  if (!root.is_object()) throw ViewStateError(file.string() + ": expected a JSON object");
  if (const json* v = r.find("snapshot")) {
    if (!v->is_number_integer() || v->get<int>() < -1) r.fail("snapshot", "an index >= 0, or -1 for the newest");
    s.snapshot = v->get<int>();
  }
  if (const json* v = r.find("field")) {
    const auto known = std::find(std::begin(render::kFields), std::end(render::kFields),
                                 v->is_string() ? v->get<std::string>() : std::string());
    if (known == std::end(render::kFields))
      r.fail("field", "one of pore_pressure, partition, coordination, velocity, force");
    s.field = *known;
  }
  if (const json* v = r.find("clip_axis")) {
    if (!v->is_number_integer() || v->get<int>() < -1 || v->get<int>() > 2)
      r.fail("clip_axis", "0, 1 or 2 (x, y, z), or -1 for no cut");
    s.clip_axis = v->get<int>();
  }
  if (r.find("region")) {
    RegionBox box{r.vector("region/lo"), r.vector("region/hi")};
    for (int a = 0; a < 3; ++a)
      if (!(box.lo[a] < box.hi[a])) r.fail("region", "lo below hi on every axis");
    s.region = box;
  }
  if (r.find("camera")) {
    Camera c{r.vector("camera/position"), r.vector("camera/focal_point"), r.vector("camera/view_up")};
    const json* scale = r.find("camera/parallel_scale");
    c.parallel_scale = scale ? r.number(*scale, "camera/parallel_scale") : 0.0;
    if (!(c.parallel_scale > 0.0)) r.fail("camera/parallel_scale", "half the view's height in m, > 0");
    s.camera = c;
  }
  return s;
}

}  // namespace

ViewState read_view_state(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ViewStateError(file.string() + ": cannot read the view state");
  try {
    return parse(file, json::parse(in));
  } catch (const json::exception& e) {
    throw ViewStateError(file.string() + ": not a view state (" + e.what() + ")");
  }
}

void write_view_state(const ViewState& s, const std::filesystem::path& file) {
  json root = {{"snapshot", s.snapshot}, {"field", s.field}, {"clip_axis", s.clip_axis}};
  if (s.region) root["region"] = {{"lo", s.region->lo}, {"hi", s.region->hi}};
  if (s.camera)
    root["camera"] = {{"position", s.camera->position}, {"focal_point", s.camera->focal_point},
                      {"view_up", s.camera->view_up}, {"parallel_scale", s.camera->parallel_scale}};
  const std::filesystem::path temporary = file.string() + ".partial";
  {
    std::ofstream out(temporary);
    out << root.dump(2) << '\n';
    if (!out) throw ViewStateError(temporary.string() + ": cannot write the view state");
  }
  std::filesystem::rename(temporary, file);
}

}  // namespace quicksand::gui
