// `quicksand render RUN`: PNG frames of a run directory's snapshots (render/).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace quicksand::apps {

struct RenderArgs {
  std::string run_dir, out_dir = "frames", frames = "last", clip = "y", size = "1024x768", colourmap = "auto";
  std::vector<std::string> fields;
  std::vector<double> range;        // LO HI: the colour range of every frame; empty: each its own
  double cut_at = 0.5;              // where the cut is, a fraction of the box along its axis
  double chains_above = -1.0;       // N; < 0: the mean |force|
};

CLI::App* add_render_command(CLI::App& app, RenderArgs& args);
// A frame size "WxH" with 16 <= W, H <= 8192; false when it is not one. `check_frame_size` is the
// option check (CLI11) with its message.
bool parse_frame_size(const std::string& text, int& width, int& height);
std::string check_frame_size(const std::string& text);
// Exit status: 0, 1 (no display, failed write), 2 (bad run directory: RunReadError propagates).
int render_command(const RenderArgs& args, int argc, char** argv);

}  // namespace quicksand::apps
