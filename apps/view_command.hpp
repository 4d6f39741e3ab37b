// `quicksand view RUN`: the Qt viewer's window on a run directory (gui/), or with --screenshot
// the same view drawn offscreen into a PNG, for scripts and CI (with --window: the whole window,
// its panels included).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace quicksand::apps {

struct ViewArgs {
  std::string run_dir, state, screenshot, size = "1200x800";
  bool window = false;
};

CLI::App* add_view_command(CLI::App& app, ViewArgs& args);
// Exit status: 0; 1 no display; 2 a bad run directory or view state (the message names the file).
int view_command(const ViewArgs& args, int argc, char** argv);

}  // namespace quicksand::apps
