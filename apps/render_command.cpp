#include "apps/render_command.hpp"

#include <vtkRenderWindow.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <set>
#include <sstream>

#include "render/frame.hpp"
#include "render/headless.hpp"
#include "render/run_reader.hpp"

namespace quicksand::apps {
namespace {

namespace fs = std::filesystem;

// `last`, `all`, or N: N snapshots spread evenly over the run, the first and last included.
std::vector<render::SnapshotEntry> choose(const std::vector<render::SnapshotEntry>& all,
                                          const std::string& frames) {
  if (frames == "last") return {all.back()};
  if (frames == "all") return all;
  const std::size_t n = std::min<std::size_t>(std::stoul(frames), all.size());
  std::set<std::size_t> picked;
  for (std::size_t k = 0; k < n; ++k)
    picked.insert(n == 1 ? all.size() - 1 : (k * (all.size() - 1) + (n - 1) / 2) / (n - 1));
  std::vector<render::SnapshotEntry> out;
  for (std::size_t k : picked) out.push_back(all[k]);
  return out;
}

std::string frame_name(const std::string& field, long long step) {
  std::ostringstream s;
  s << field << "_step_" << std::setw(10) << std::setfill('0') << step << ".png";
  return s.str();
}

}  // namespace

CLI::App* add_render_command(CLI::App& app, RenderArgs& args) {
  auto* render = app.add_subcommand("render", "Render PNG frames of a run directory (offscreen; "
                                              "under xvfb-run when there is no X display)");
  render->add_option("run", args.run_dir, "run directory written by `quicksand run`")->required();
  render->add_option("-o,--output", args.out_dir, "directory for the PNG frames (created)");
  render->add_option("--field", args.fields,
                     "colour by (several: a frame each); default pore_pressure with pore water, "
                     "else coordination")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(render::kFields), std::end(render::kFields))));
  render->add_option("--frames", args.frames, "last, all, or N frames spread over the run")
      ->check([](const std::string& v) {
        if (v == "last" || v == "all") return std::string();
        const bool number = !v.empty() && v.find_first_not_of("0123456789") == std::string::npos &&
                            std::stoul(v) > 0;
        return number ? std::string() : "expected last, all or a number of frames >= 1, got " + v;
      });
  render->add_option("--colormap", args.colourmap,
                     "auto (default: cool-warm, a diverging map, for the signed pore_pressure and "
                     "volumetric_strain, centred on 0 or the field's mean; viridis for magnitudes), "
                     "viridis or cool-warm")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(render::kColourMaps), std::end(render::kColourMaps))));
  render->add_option("--clip", args.clip, "cut the sample at the middle of this axis and look "
                                          "along it (none: the whole sample from +y)")
      ->check(CLI::IsMember({"x", "y", "z", "none"}));
  render->add_option("--cut-at", args.cut_at, "where the cut is, a fraction of the box along its axis "
                                              "(default 0.5: the middle)")
      ->check(CLI::Range(0.0, 1.0));
  render->add_option("--range", args.range, "LO HI: the same colour range for every frame (the field's units); "
                                            "default: each frame its own")
      ->expected(2)
      ->check([](const std::string& v) {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        return !v.empty() && *end == '\0' && std::isfinite(x) ? std::string() : "expected a finite number, got " + v;
      });
  render->add_option("--chains-above", args.chains_above, "draw the force chains of |force| above this (N); "
                                                          "default: the mean contact force")
      ->check(CLI::NonNegativeNumber);
  render->add_option("--size", args.size, "frame size in pixels, WxH")->check(check_frame_size);
  return render;
}

bool parse_frame_size(const std::string& text, int& width, int& height) {
  char x = 0;
  std::istringstream in(text);
  return (in >> width >> x >> height) && x == 'x' && in.peek() == EOF && width >= 16 && height >= 16 &&
         width <= 8192 && height <= 8192;
}

std::string check_frame_size(const std::string& text) {
  int w = 0, h = 0;
  return parse_frame_size(text, w, h) ? std::string()
                                      : "expected WxH with 16 <= W, H <= 8192, e.g. 1024x768, got " + text;
}

int render_command(const RenderArgs& args, int argc, char** argv) {
  // Read before looking for a display: a bad run directory is reported without starting Xvfb.
  const auto all = render::read_run_collection(args.run_dir);
  const auto chosen = choose(all, args.frames);
  render::FrameOptions options;
  options.clip_axis = args.clip == "none" ? -1 : args.clip[0] - 'x';
  options.colourmap = args.colourmap;
  options.cut_at = args.cut_at;
  if (args.chains_above >= 0.0) options.chain_threshold = args.chains_above;
  if (args.range.size() == 2) {
    if (!(args.range[0] < args.range[1])) {
      std::cerr << "quicksand: --range " << args.range[0] << " " << args.range[1] << ": expected LO below HI\n";
      return 2;
    }
    options.range = std::array{args.range[0], args.range[1]};
  }
  parse_frame_size(args.size, options.width, options.height);
  return render::with_display(argc, argv, [&](void* display) {
    const auto window = render::offscreen_window(display);
    fs::create_directories(args.out_dir);
    for (const render::SnapshotEntry& e : chosen) {
      const render::SnapshotData snap = render::read_snapshot(e.vtm);
      std::vector<std::string> fields = args.fields;
      if (fields.empty()) fields = {snap.pores ? "pore_pressure" : "coordination"};
      for (const std::string& field : fields) {
        options.field = field;
        const fs::path png = fs::path(args.out_dir) / frame_name(field, snap.step);
        render::render_frame(snap, options, window, png);
        std::cout << png.string() << "\n";
      }
    }
    return 0;
  });
}

}  // namespace quicksand::apps
