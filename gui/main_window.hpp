// The viewer's window (`quicksand view RUN`): the frame of a snapshot in an interactive 3D view
// (turn, zoom), a time slider with play and "follow the newest" for a run still writing, the
// field and the cut, a box region with the plugin filters' measures, and saving a screenshot or
// the view state. Errors go to the status bar and stderr; the window stays usable.
#pragma once

#include <QMainWindow>
#include <QString>
#include <QTimer>

#include <filesystem>
#include <memory>
#include <optional>

#include "gui/region.hpp"
#include "gui/view_state.hpp"
#include "gui/viewer_scene.hpp"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QGroupBox;
class QLabel;
class QPushButton;
class QSlider;
class QVTKOpenGLNativeWidget;
class vtkGenericOpenGLRenderWindow;

namespace quicksand::gui {

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(std::filesystem::path run_dir, ViewState state = {});
  ~MainWindow() override;

  // What the window shows, for tests and scripts.
  const ViewState& state() const { return state_; }
  int snapshot_count() const { return scene_ ? static_cast<int>(scene_->size()) : 0; }
  int snapshot_index() const;
  const std::optional<RegionMeasures>& region_measures() const { return measures_; }
  QString status_text() const { return status_; }
  QString time_text() const;
  QString region_text() const;
  QSize view_size() const;  // the 3D view's pixels, as a screenshot has them

 public slots:
  void set_snapshot(int index);
  void set_field(const QString& field);
  void set_clip_axis(int axis);  // 0-2, -1 for no cut
  void set_region(const std::optional<quicksand::gui::RegionBox>& box);
  // Reads run.pvd again (also every second): new snapshots join the slider, and the view moves to
  // the newest when following it. Returns whether snapshots were added.
  bool refresh_run();
  void set_follow_newest(bool on);
  bool save_screenshot(const QString& png);
  bool save_state(const QString& file);

 private:
  void build_widgets();
  void build_menus();
  void open_run();
  void redraw();
  void update_time_controls();
  void update_region_panel();
  void region_from_spin_boxes();
  void report(const QString& message);
  void step_play();

  std::filesystem::path run_dir_;
  ViewState state_;
  std::unique_ptr<ViewerScene> scene_;
  std::optional<RegionMeasures> measures_;
  QString status_;
  bool updating_ = false;  // widgets set from the state: no feedback into it

  QVTKOpenGLNativeWidget* view_ = nullptr;
  vtkGenericOpenGLRenderWindow* window_ = nullptr;
  QSlider* slider_ = nullptr;
  QLabel* time_label_ = nullptr;
  QPushButton* play_ = nullptr;
  QCheckBox* follow_ = nullptr;
  QComboBox* field_ = nullptr;
  QComboBox* clip_ = nullptr;
  QGroupBox* region_group_ = nullptr;
  QDoubleSpinBox* bounds_[6] = {};  // lo x, hi x, lo y, ... in mm
  QLabel* region_label_ = nullptr;
  QTimer play_timer_, live_timer_;
};

}  // namespace quicksand::gui
