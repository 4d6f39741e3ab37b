// The viewer's speed on a run directory (issue 15's targets, on the 14000-grain run of
// bench/viewer_14000.toml): the window's first frame within 2 s of the command, a snapshot change
// redrawn within 0.3 s (playing forward, and a jump to a snapshot not read yet), a region move
// measured and redrawn within 0.1 s; and its resident memory as it goes through every snapshot. Run under a display (xvfb-run); prints a summary and
// `RESULT {json}`. Timed on the real window, as a user sees it; never a test.
#include <QApplication>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>
#include <QWindow>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "gui/main_window.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Seconds since this process started (the command), from /proc: field 22 of stat against uptime.
double seconds_since_process_start() {
  std::ifstream stat("/proc/self/stat"), uptime("/proc/uptime");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  std::istringstream fields(text.substr(text.rfind(')') + 2));
  std::string field;
  for (int k = 3; k <= 22; ++k) fields >> field;  // the state is field 3
  double up = 0.0;
  uptime >> up;
  return up - std::stod(field) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double resident_mb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1.0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

template <class Action>
double timed(Action&& action) {
  const auto t = Clock::now();
  action();
  QApplication::processEvents();
  return seconds_since(t);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"Time the viewer's window on a run directory"};
  std::string run;
  int rounds = 3;
  cli.add_option("run", run, "run directory (bench/viewer_14000.toml's)")->required();
  cli.add_option("--rounds", rounds, "passes through every snapshot")->check(CLI::PositiveNumber);
  CLI11_PARSE(cli, argc, argv);

  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  quicksand::gui::MainWindow window(run);
  window.resize(1400, 900);
  window.show();
  while (!window.windowHandle() || !window.windowHandle()->isExposed()) QApplication::processEvents();
  window.set_snapshot(window.snapshot_index());  // drawn at the exposed size
  QApplication::processEvents();
  const double first_frame = seconds_since_process_start();
  if (!window.status_text().isEmpty()) {
    std::cerr << "viewer_bench: " << window.status_text().toStdString() << "\n";
    return 1;
  }

  // Playing: the next snapshot, a play interval after the last (its read has had time to run in
  // the background); a jump: a snapshot two back, read on demand; a region move: the box shifted.
  std::vector<double> play_s, jump_s, region_s, memory_mb;
  const auto region = quicksand::gui::central_region(window.scene()->snapshot(), quicksand::gui::Region::Shape::box, 0.5);
  const int n = window.snapshot_count();
  for (int r = 0; r < rounds; ++r) {
    for (int i = 0; i < n; ++i) {
      window.set_snapshot(i);
      const auto wait = Clock::now();
      while (seconds_since(wait) < 0.3) QApplication::processEvents();
      play_s.push_back(timed([&] { window.set_snapshot((i + 1) % n); }));
      jump_s.push_back(timed([&] { window.set_snapshot((i + n - 1) % n); }));
      auto moved = region;
      for (int a = 0; a < 3; ++a) moved.lo[a] += 1e-4 * (i + 1), moved.hi[a] += 1e-4 * (i + 1);
      region_s.push_back(timed([&] { window.set_region(moved); }));
    }
    memory_mb.push_back(resident_mb());
  }
  const auto max = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
  const nlohmann::json result = {
      {"run", run}, {"snapshots", n}, {"first_frame_s", first_frame},
      {"play_step_median_s", median(play_s)}, {"play_step_max_s", max(play_s)},
      {"jump_median_s", median(jump_s)}, {"jump_max_s", max(jump_s)},
      {"region_move_median_s", median(region_s)}, {"region_move_max_s", max(region_s)},
      {"resident_mb_after_each_round", memory_mb}};
  std::cout << "first frame " << first_frame << " s after the command; next snapshot (playing) median "
            << median(play_s) << " s; a jump to a snapshot not read median " << median(jump_s)
            << " s; region move median " << median(region_s) << " s; resident memory " << memory_mb.front()
            << " -> " << memory_mb.back() << " MB\nRESULT " << result.dump() << "\n";
  return 0;
}
