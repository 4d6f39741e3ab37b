#include "apps/view_command.hpp"

#include <QApplication>
#include <QElapsedTimer>
#include <QWindow>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkRenderWindow.h>

#include <cstdio>
#include <iostream>

#include "apps/render_command.hpp"
#include "gui/main_window.hpp"
#include "gui/view_state.hpp"
#include "gui/viewer_scene.hpp"
#include "render/frame.hpp"
#include "render/headless.hpp"

namespace quicksand::apps {
namespace {

int screenshot(const ViewArgs& args, const gui::ViewState& state, int argc, char** argv) {
  int width = 0, height = 0;
  parse_frame_size(args.size, width, height);
  gui::ViewerScene scene(gui::stage_directory(args.run_dir, state));  // a bad run directory is reported before any display
  return render::with_display(argc, argv, [&](void* display) {
    const auto window = render::offscreen_window(display);
    window->SetSize(width, height);
    scene.show(state, window, width, height);
    window->Render();
    render::write_png(window, args.screenshot);
    std::cout << args.screenshot << "\n";
    return 0;
  });
}

// The whole window as it shows the state, drawn under a display (Xvfb when there is none).
int window_screenshot(const ViewArgs& args, const gui::ViewState& state, int argc, char** argv) {
  int width = 0, height = 0;
  parse_frame_size(args.size, width, height);
  gui::ViewerScene scene(gui::stage_directory(args.run_dir, state));  // a bad run directory: exit 2 first
  return render::with_display(argc, argv, [&](void*) {
    QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
    QApplication application(argc, argv);
    gui::MainWindow window(args.run_dir, state);
    window.resize(width, height);
    window.show();
    // Until the window is shown and its size has settled (the docks' minimum sizes may grow it):
    // the resized view is composed again on the event loop's next turn.
    QElapsedTimer waited;
    waited.start();
    QSize last;
    for (int steady = 0; steady < 5 && waited.elapsed() < 10000;) {
      QApplication::processEvents(QEventLoop::AllEvents, 50);
      const bool shown = window.windowHandle() && window.windowHandle()->isExposed();
      steady = shown && window.size() == last ? steady + 1 : 0;
      last = window.size();
    }
    QApplication::processEvents();
    if (!window.status_text().isEmpty()) {
      std::cerr << "quicksand: " << window.status_text().toStdString() << "\n";
      return 2;
    }
    const QString temporary = QString::fromStdString(args.screenshot + ".partial");
    if (!window.grab().save(temporary, "PNG") || std::rename(temporary.toLocal8Bit().constData(), args.screenshot.c_str()) != 0) {
      std::cerr << "quicksand: " << args.screenshot << ": cannot write the PNG file\n";
      return 5;
    }
    std::cout << args.screenshot << "\n";
    return 0;
  });
}

}  // namespace

CLI::App* add_view_command(CLI::App& app, ViewArgs& args) {
  auto* view = app.add_subcommand("view", "Open the viewer on a run directory (finished or still "
                                          "running); --screenshot draws the view into a PNG instead");
  view->add_option("run", args.run_dir, "run directory written by `quicksand run`")->required();
  view->add_option("--state", args.state, "a view state saved by the viewer (File > Save view state)");
  view->add_option("--screenshot", args.screenshot, "draw the view into this PNG without a window");
  view->add_option("--size", args.size, "the window or the screenshot in pixels, WxH")->check(check_frame_size);
  view->add_flag("--window", args.window, "with --screenshot: the whole window, its panels included")
      ->needs(view->get_option("--screenshot"));
  return view;
}

int view_command(const ViewArgs& args, int argc, char** argv) {
  gui::ViewState state;
  try {
    if (!args.state.empty()) state = gui::read_view_state(args.state);
  } catch (const gui::ViewStateError& e) {
    std::cerr << "quicksand: " << e.what() << "\n";
    return 2;
  }
  if (args.window) return window_screenshot(args, state, argc, argv);
  if (!args.screenshot.empty()) return screenshot(args, state, argc, argv);
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication application(argc, argv);
  gui::MainWindow window(args.run_dir, state);
  int width = 0, height = 0;
  parse_frame_size(args.size, width, height);
  window.resize(width, height);
  window.show();
  return QApplication::exec();
}

}  // namespace quicksand::apps
