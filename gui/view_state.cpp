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

template <std::size_t N>
std::string names_of(const char* const (&list)[N]) {
  std::string names;
  for (const char* f : list) names += (names.empty() ? "" : ", ") + std::string(f);
  return names;
}

// One of a list of names, or the key's failure naming them.
template <std::size_t N>
std::string one_of(const Reader& r, const json& v, const char* key, const char* const (&list)[N]) {
  const auto known = std::find(std::begin(list), std::end(list), v.is_string() ? v.get<std::string>() : std::string());
  if (known == std::end(list)) r.fail(key, "one of " + names_of(list));
  return *known;
}

Region parse_region(const Reader& r) {
  const json* shape = r.find("region/shape");
  const std::string name = !shape ? "box" : shape->is_string() ? shape->get<std::string>() : "";
  if (name == "sphere") {
    const json* radius = r.find("region/radius");
    const Region sphere = Region::sphere(r.vector("region/centre"), radius ? r.number(*radius, "region/radius") : 0.0);
    if (!(sphere.radius > 0.0)) r.fail("region/radius", "the sphere's radius in m, > 0");
    return sphere;
  }
  if (name != "box") r.fail("region/shape", "\"box\" or \"sphere\"");
  const Region box = Region::box(r.vector("region/lo"), r.vector("region/hi"));
  for (int a = 0; a < 3; ++a)
    if (!(box.lo[a] < box.hi[a])) r.fail("region", "lo below hi on every axis");
  return box;
}

json region_json(const Region& region) {
  if (region.shape == Region::Shape::sphere)
    return {{"shape", "sphere"}, {"centre", region.centre}, {"radius", region.radius}};
  return {{"shape", "box"}, {"lo", region.lo}, {"hi", region.hi}};
}

ViewState parse(const std::filesystem::path& file, const json& root) {
  const Reader r{file, root};
  ViewState s;
  if (!root.is_object()) throw ViewStateError(file.string() + ": expected a JSON object");
  if (const json* v = r.find("stage")) {
    const std::string stage = v->is_string() ? v->get<std::string>() : "?";
    if (stage != "shear" && stage != "compression") r.fail("stage", "\"shear\" or \"compression\"");
    s.stage = stage == "compression" ? stage : "";
  }
  if (const json* v = r.find("snapshot")) {
    if (!v->is_number_integer() || v->get<int>() < -1) r.fail("snapshot", "an index >= 0, or -1 for the newest");
    s.snapshot = v->get<int>();
  }
  if (const json* v = r.find("field")) s.field = one_of(r, *v, "field", render::kFields);
  if (const json* v = r.find("colourmap")) s.colourmap = one_of(r, *v, "colourmap", render::kColourMaps);
  if (const json* v = r.find("clip_axis")) {
    if (!v->is_number_integer() || v->get<int>() < -1 || v->get<int>() > 2)
      r.fail("clip_axis", "0, 1 or 2 (x, y, z), or -1 for no cut");
    s.clip_axis = v->get<int>();
  }
  if (const json* v = r.find("cut_at")) {
    s.cut_at = r.number(*v, "cut_at");
    if (!(s.cut_at >= 0.0 && s.cut_at <= 1.0)) r.fail("cut_at", "a fraction of the box in [0, 1]");
  }
  if (const json* v = r.find("chain_threshold")) {
    s.chain_threshold = r.number(*v, "chain_threshold");
    if (!(*s.chain_threshold >= 0.0)) r.fail("chain_threshold", "a force in N, >= 0");
  }
  if (const json* v = r.find("colour_range")) {
    if (!v->is_array() || v->size() != 2) r.fail("colour_range", "[low, high] in the field's units");
    s.colour_range = {r.number((*v)[0], "colour_range"), r.number((*v)[1], "colour_range")};
    if (!((*s.colour_range)[0] < (*s.colour_range)[1])) r.fail("colour_range", "low below high");
  }
  if (r.find("region")) s.region = parse_region(r);
  if (const json* v = r.find("picked")) {
    if (!v->is_number_integer() || v->get<long long>() < 0) r.fail("picked", "a grain id >= 0");
    s.picked = v->get<long long>();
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

std::filesystem::path stage_directory(const std::filesystem::path& run_dir, const ViewState& state) {
  return state.stage.empty() ? run_dir : run_dir / state.stage;
}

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
  json root = {{"stage", s.stage.empty() ? "shear" : s.stage}, {"snapshot", s.snapshot}, {"cut_at", s.cut_at}, {"field", s.field}, {"colourmap", s.colourmap}, {"clip_axis", s.clip_axis}};
  if (s.colour_range) root["colour_range"] = *s.colour_range;
  if (s.region) root["region"] = region_json(*s.region);
  if (s.picked) root["picked"] = *s.picked;
  if (s.chain_threshold) root["chain_threshold"] = *s.chain_threshold;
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
