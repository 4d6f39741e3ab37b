// The viewer's window (`quicksand view RUN`): the frame of a snapshot in an interactive 3D view
// (turn, zoom, click a grain to pick it), a time slider with play and "follow the newest" for a
// run still writing, the stage (a triaxial run's compression or shear), the field and its colour
// range, the cut, a box or sphere region dragged in the view with the plugin filters' measures
// and their series over every snapshot, the run's series chart with a cursor at the snapshot
// shown, and saving a screenshot, the region's series or the view state. Errors go to the status
// bar and stderr; the window stays usable.
#pragma once

#include <QMainWindow>
#include <QString>
#include <QTimer>

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "gui/grain_pick.hpp"
#include "gui/region.hpp"
#include "gui/region_series.hpp"
#include "gui/view_state.hpp"
#include "gui/viewer_scene.hpp"
#include "render/series_reader.hpp"

class QAction;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QGroupBox;
class QLabel;
class QPushButton;
class QSlider;
class QStackedWidget;
class QVTKOpenGLNativeWidget;
class vtkGenericOpenGLRenderWindow;

namespace quicksand::gui {

class RegionWidget;
class SeriesChart;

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
  const std::optional<GrainReport>& grain_report() const { return grain_; }
  const std::vector<RegionSeriesRow>& region_rows() const { return region_rows_; }
  QString status_text() const { return status_; }
  QString time_text() const;
  QString region_text() const;
  QString grain_text() const;
  QStringList stages() const;  // "shear" and "compression" for a triaxial run, else empty
  QSize view_size() const;     // the 3D view's pixels, as a screenshot has them
  QWidget* view_widget() const;
  const SeriesChart& series_chart() const { return *series_chart_; }
  const SeriesChart& region_chart() const { return *region_chart_; }
  RegionWidget& region_widget() { return *region_widget_; }
  const ViewerScene* scene() const { return scene_.get(); }

 public slots:
  void set_snapshot(int index);
  void set_field(const QString& field);
  void set_colourmap(const QString& map);
  void set_colour_range(const std::optional<std::array<double, 2>>& range);
  void set_clip_axis(int axis);  // 0-2, -1 for no cut
  void set_cut_at(double fraction);  // the cut's place along its axis, 0-1
  void set_chain_threshold(const std::optional<double>& newtons);  // unset: the mean |force|
  void set_stage(const QString& stage);  // "shear" (the run's own snapshots) or "compression"
  void set_region(const std::optional<quicksand::gui::Region>& region);
  void set_picked(const std::optional<long long>& id);
  // Picks the grain drawn at a point of the view widget (Qt's coordinates); false on none.
  bool pick_at(const QPoint& point);
  void set_series_plot(int choice);  // 0 q against p', 1 p' and q against eps_z, 2 u_b against eps_z
  // The region's measures over every snapshot of the stage, charted beside the whole sample's.
  bool compute_region_series();
  bool save_region_series(const QString& csv);
  // Reads run.pvd again (also every second): new snapshots join the slider, and the view moves to
  // the newest when following it. Returns whether snapshots were added.
  bool refresh_run();
  void set_follow_newest(bool on);
  bool save_screenshot(const QString& png);
  bool save_state(const QString& file);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  QWidget* build_view_panel(QWidget* parent);
  QWidget* build_region_panel(QWidget* parent);
  void build_time_bar();
  void build_docks();
  void build_menus();
  void open_run();
  void read_series();
  void redraw();
  void update_time_controls();
  void update_region_panel();
  void update_series_cursor();
  void update_region_chart();
  void region_from_spin_boxes();
  void report(const QString& message);
  bool save(const QString& file, const std::function<void()>& write);
  void step_play();
  std::filesystem::path stage_dir() const;

  std::filesystem::path run_dir_;
  ViewState state_;
  std::unique_ptr<ViewerScene> scene_;
  std::optional<render::SeriesTable> series_;
  std::optional<RegionMeasures> measures_;
  std::optional<GrainReport> grain_;
  std::vector<RegionSeriesRow> region_rows_;
  QString status_;
  bool updating_ = false;  // widgets set from the state: no feedback into it
  QPoint press_;           // where the left button went down (a click picks, a drag turns)
  bool redraw_pending_ = false;  // a resize asked for one
  // The camera is the user's (turned, zoomed, or from the state) and is kept from frame to frame;
  // until then each frame's own fits the view as it is sized now.
  bool camera_touched_ = false;

  QVTKOpenGLNativeWidget* view_ = nullptr;
  vtkGenericOpenGLRenderWindow* window_ = nullptr;
  std::unique_ptr<RegionWidget> region_widget_;
  QSlider* slider_ = nullptr;
  QLabel* time_label_ = nullptr;
  QPushButton* play_ = nullptr;
  QCheckBox* follow_ = nullptr;
  QComboBox* stage_ = nullptr;
  QAction* stage_action_ = nullptr;  // the stage box's place in the time bar (shown for a triaxial run)
  QComboBox* field_ = nullptr;
  QComboBox* colourmap_ = nullptr;
  QCheckBox* fix_range_ = nullptr;
  QDoubleSpinBox* range_[2] = {};
  QComboBox* clip_ = nullptr;
  QSlider* cut_at_ = nullptr;          // per mille of the box
  QDoubleSpinBox* chains_ = nullptr;   // N; its minimum reads "the mean"
  QGroupBox* region_group_ = nullptr;
  QComboBox* shape_ = nullptr;
  QStackedWidget* shape_pages_ = nullptr;
  QDoubleSpinBox* bounds_[6] = {};  // lo x, hi x, lo y, ... in mm
  QDoubleSpinBox* sphere_[4] = {};  // centre x, y, z, radius in mm
  QLabel* region_label_ = nullptr;
  QLabel* grain_label_ = nullptr;
  QComboBox* series_plot_ = nullptr;
  SeriesChart* series_chart_ = nullptr;
  SeriesChart* region_chart_ = nullptr;
  QTimer play_timer_, live_timer_;
};

}  // namespace quicksand::gui
