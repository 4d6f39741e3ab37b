#include "gui/main_window.hpp"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenuBar>
#include <QMouseEvent>
#include <QPushButton>
#include <QSlider>
#include <QStackedWidget>
#include <QStatusBar>
#include <QToolBar>
#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <utility>

#include "gui/panel_text.hpp"
#include "gui/region_widget.hpp"
#include "gui/series_chart.hpp"
#include "render/frame.hpp"

namespace quicksand::gui {
namespace {

constexpr int kPlayMs = 300;   // one snapshot every this many ms while playing
constexpr int kLiveMs = 1000;  // run.pvd read again every this many ms
constexpr int kClickPixels = 3;  // a press and release this close are a click (a pick), not a drag
const char* const kClipNames[] = {"cut x", "cut y", "cut z", "no cut"};
const char* const kSeriesPlots[] = {"q against p'", "p' and q against eps_z", "u_b against eps_z"};

QString number(double v) { return QString::number(v, 'g', 6); }

QDoubleSpinBox* millimetres(QWidget* parent) {
  auto* box = new QDoubleSpinBox(parent);
  box->setDecimals(3);
  box->setRange(-1e6, 1e6);
  box->setSingleStep(0.5);
  return box;
}

}  // namespace

MainWindow::MainWindow(std::filesystem::path run_dir, ViewState state)
    : run_dir_(std::move(run_dir)), state_(std::move(state)), camera_touched_(state_.camera.has_value()) {
  setWindowTitle(QString::fromStdString("Quicksand: " + run_dir_.string()));
  view_ = new QVTKOpenGLNativeWidget(this);
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  view_->setRenderWindow(window);
  window_ = window;
  window_->SetMultiSamples(0);
  view_->installEventFilter(this);
  setCentralWidget(view_);
  region_widget_ = std::make_unique<RegionWidget>(view_->interactor(), [this](const Region& r) { set_region(r); });
  build_time_bar();
  build_docks();
  build_menus();
  resize(1400, 900);
  connect(&play_timer_, &QTimer::timeout, this, &MainWindow::step_play);
  connect(&live_timer_, &QTimer::timeout, this, [this] { refresh_run(); });
  live_timer_.start(kLiveMs);
  open_run();
}

MainWindow::~MainWindow() = default;

void MainWindow::build_time_bar() {
  auto* time_bar = new QToolBar(tr("Time"), this);
  play_ = new QPushButton(tr("Play"), time_bar);
  play_->setCheckable(true);
  slider_ = new QSlider(Qt::Horizontal, time_bar);
  slider_->setMinimumWidth(300);
  time_label_ = new QLabel(time_bar);
  follow_ = new QCheckBox(tr("follow the newest"), time_bar);
  stage_ = new QComboBox(time_bar);
  time_bar->addWidget(play_);
  time_bar->addWidget(slider_);
  time_bar->addWidget(time_label_);
  time_bar->addWidget(follow_);
  stage_action_ = time_bar->addWidget(stage_);
  addToolBar(Qt::BottomToolBarArea, time_bar);
  connect(slider_, &QSlider::valueChanged, this, [this](int v) { if (!updating_) set_snapshot(v); });
  connect(play_, &QPushButton::toggled, this, [this](bool on) { on ? play_timer_.start(kPlayMs) : play_timer_.stop(); });
  connect(stage_, &QComboBox::currentTextChanged, this, [this](const QString& s) { if (!updating_) set_stage(s); });
}

QWidget* MainWindow::build_view_panel(QWidget* parent) {
  auto* group = new QGroupBox(tr("View"), parent);
  auto* form = new QFormLayout(group);
  field_ = new QComboBox(group);
  for (const char* f : render::kFields) field_->addItem(f);
  colourmap_ = new QComboBox(group);
  for (const char* c : render::kColourMaps) colourmap_->addItem(c);
  colourmap_->setToolTip(tr("auto: cool-warm (diverging, centred on 0 or the mean) for pore pressure and "
                            "volumetric strain, viridis for magnitudes"));
  fix_range_ = new QCheckBox(tr("fixed over time"), group);
  auto* range = new QHBoxLayout;
  for (QDoubleSpinBox*& box : range_) {
    box = new QDoubleSpinBox(group);
    box->setDecimals(6);
    box->setRange(-1e12, 1e12);
    range->addWidget(box);
    connect(box, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double) {
      if (!updating_ && fix_range_->isChecked()) set_colour_range(std::array{range_[0]->value(), range_[1]->value()});
    });
  }
  clip_ = new QComboBox(group);
  for (const char* c : kClipNames) clip_->addItem(c);
  cut_at_ = new QSlider(Qt::Horizontal, group);
  cut_at_->setRange(0, 1000);
  chains_ = new QDoubleSpinBox(group);
  chains_->setDecimals(6);
  chains_->setRange(-1.0, 1e6);
  chains_->setSingleStep(1e-4);
  chains_->setSpecialValueText(tr("the mean |force|"));
  form->addRow(tr("colour by"), field_);
  form->addRow(tr("colours"), colourmap_);
  form->addRow(tr("colour range"), fix_range_);
  form->addRow(range);
  form->addRow(tr("view"), clip_);
  form->addRow(tr("cut at"), cut_at_);
  form->addRow(tr("chains above (N)"), chains_);
  connect(cut_at_, &QSlider::valueChanged, this, [this](int v) { if (!updating_) set_cut_at(v / 1000.0); });
  connect(chains_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double v) {
    if (!updating_) set_chain_threshold(v < 0.0 ? std::nullopt : std::optional(v));
  });
  connect(field_, &QComboBox::currentTextChanged, this, [this](const QString& f) { if (!updating_) set_field(f); });
  connect(colourmap_, &QComboBox::currentTextChanged, this, [this](const QString& c) { if (!updating_) set_colourmap(c); });
  connect(fix_range_, &QCheckBox::toggled, this, [this](bool on) {
    if (updating_) return;
    set_colour_range(on && scene_ ? std::optional(scene_->field_range()) : std::nullopt);
  });
  connect(clip_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int i) { if (!updating_) set_clip_axis(i == 3 ? -1 : i); });
  return group;
}

QWidget* MainWindow::build_region_panel(QWidget* parent) {
  region_group_ = new QGroupBox(tr("Region (mm), dragged in the view"), parent);
  region_group_->setCheckable(true);
  region_group_->setChecked(false);
  auto* layout = new QVBoxLayout(region_group_);
  shape_ = new QComboBox(region_group_);
  shape_->addItems({tr("box"), tr("sphere")});
  layout->addWidget(shape_);
  shape_pages_ = new QStackedWidget(region_group_);
  auto* box_page = new QWidget(shape_pages_);
  auto* box_form = new QFormLayout(box_page);
  const char* const box_names[] = {"x from", "x to", "y from", "y to", "z from", "z to"};
  for (int k = 0; k < 6; ++k) box_form->addRow(tr(box_names[k]), bounds_[k] = millimetres(box_page));
  auto* sphere_page = new QWidget(shape_pages_);
  auto* sphere_form = new QFormLayout(sphere_page);
  const char* const sphere_names[] = {"centre x", "centre y", "centre z", "radius"};
  for (int k = 0; k < 4; ++k) sphere_form->addRow(tr(sphere_names[k]), sphere_[k] = millimetres(sphere_page));
  shape_pages_->addWidget(box_page);
  shape_pages_->addWidget(sphere_page);
  layout->addWidget(shape_pages_);
  for (QDoubleSpinBox* box : bounds_)
    connect(box, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double) { if (!updating_) region_from_spin_boxes(); });
  for (QDoubleSpinBox* box : sphere_)
    connect(box, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double) { if (!updating_) region_from_spin_boxes(); });
  region_label_ = new QLabel(region_group_);
  region_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(region_label_);
  auto* over_time = new QPushButton(tr("Over every snapshot"), region_group_);
  auto* save = new QPushButton(tr("Save its series..."), region_group_);
  layout->addWidget(over_time);
  layout->addWidget(save);
  connect(over_time, &QPushButton::clicked, this, [this] { compute_region_series(); });
  connect(save, &QPushButton::clicked, this, [this] {
    const QString csv = QFileDialog::getSaveFileName(this, tr("Region series"), "region.csv", "CSV (*.csv)");
    if (!csv.isEmpty()) save_region_series(csv);
  });
  const auto restart = [this] {
    if (updating_) return;
    const auto shape = shape_->currentIndex() == 1 ? Region::Shape::sphere : Region::Shape::box;
    set_region(region_group_->isChecked() && scene_ ? std::optional(central_region(scene_->snapshot(), shape, 0.5))
                                                    : std::nullopt);
  };
  connect(region_group_, &QGroupBox::toggled, this, restart);
  connect(shape_, qOverload<int>(&QComboBox::currentIndexChanged), this, restart);
  return region_group_;
}

void MainWindow::build_docks() {
  auto* panel = new QWidget(this);
  auto* layout = new QVBoxLayout(panel);
  layout->addWidget(build_view_panel(panel));
  layout->addWidget(build_region_panel(panel));
  layout->addStretch();
  auto* dock = new QDockWidget(tr("View and region"), this);
  dock->setWidget(panel);
  addDockWidget(Qt::RightDockWidgetArea, dock);

  grain_label_ = new QLabel(tr("Click a grain to pick it."), this);
  grain_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  grain_label_->setAlignment(Qt::AlignTop | Qt::AlignLeft);
  auto* grain_dock = new QDockWidget(tr("Picked grain"), this);
  grain_dock->setWidget(grain_label_);
  addDockWidget(Qt::RightDockWidgetArea, grain_dock);

  auto* charts = new QWidget(this);
  auto* row = new QHBoxLayout(charts);
  auto* left = new QVBoxLayout;
  series_plot_ = new QComboBox(charts);
  for (const char* p : kSeriesPlots) series_plot_->addItem(p);
  series_chart_ = new SeriesChart(charts);
  left->addWidget(series_plot_);
  left->addWidget(series_chart_);
  row->addLayout(left);
  region_chart_ = new SeriesChart(charts);
  row->addWidget(region_chart_);
  connect(series_plot_, qOverload<int>(&QComboBox::currentIndexChanged), this, &MainWindow::set_series_plot);
  auto* chart_dock = new QDockWidget(tr("Series"), this);
  chart_dock->setWidget(charts);
  addDockWidget(Qt::BottomDockWidgetArea, chart_dock);
}

void MainWindow::build_menus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->addAction(tr("Save &screenshot..."), this, [this] {
    const QString png = QFileDialog::getSaveFileName(this, tr("Screenshot"), "view.png", "PNG (*.png)");
    if (!png.isEmpty()) save_screenshot(png);
  });
  file->addAction(tr("Save view &state..."), this, [this] {
    const QString json = QFileDialog::getSaveFileName(this, tr("View state"), "view.json", "JSON (*.json)");
    if (!json.isEmpty()) save_state(json);
  });
  file->addAction(tr("&Quit"), this, &QWidget::close);
}

std::filesystem::path MainWindow::stage_dir() const { return stage_directory(run_dir_, state_); }

QStringList MainWindow::stages() const {
  if (!std::filesystem::exists(run_dir_ / "compression" / "run.pvd")) return {};
  return {"shear", "compression"};
}

// A folder with no run yet (or a broken run.pvd) leaves the window open: the live timer tries again.
void MainWindow::open_run() {
  updating_ = true;
  stage_->clear();
  stage_->addItems(stages());
  stage_action_->setVisible(!stages().isEmpty());
  stage_->setCurrentText(state_.stage.empty() ? "shear" : QString::fromStdString(state_.stage));
  updating_ = false;
  try {
    scene_ = std::make_unique<ViewerScene>(stage_dir());
  } catch (const std::exception& e) {
    scene_.reset();
    report(e.what());
    return;
  }
  read_series();
  update_region_chart();
  redraw();
}

// The chart waits for a series.csv that is not there yet (a run's first rows).
void MainWindow::read_series() {
  const std::filesystem::path csv = stage_dir() / "series.csv";
  series_.reset();
  if (std::filesystem::exists(csv)) {
    try {
      series_ = render::read_series(csv);
    } catch (const std::exception& e) {
      report(e.what());
    }
  }
  set_series_plot(series_plot_->currentIndex());
}

void MainWindow::set_series_plot(int choice) {
  std::vector<Curve> curves;
  QString x_label, y_label;
  try {
    if (series_ && series_->rows() > 0) {
      const render::SeriesTable& s = *series_;
      if (choice == 0) {
        curves = {{"effective", s.column("p_eff"), s.column("q_eff"), QColor(31, 119, 180)},
                  {"total", s.column("p"), s.column("q"), QColor(150, 150, 150), true}};
        x_label = tr("p (Pa)"), y_label = tr("q (Pa)");
      } else if (choice == 1) {
        curves = {{"p'", s.column("eps_z"), s.column("p_eff"), QColor(31, 119, 180)},
                  {"q'", s.column("eps_z"), s.column("q_eff"), QColor(214, 39, 40), true}};
        x_label = tr("eps_z"), y_label = tr("stress (Pa)");
      } else {
        curves = {{"u_b", s.column("eps_z"), s.column("u_b"), QColor(44, 160, 44)}};
        x_label = tr("eps_z"), y_label = tr("bulk pore pressure (Pa)");
      }
    }
  } catch (const std::exception& e) {
    report(e.what());
    curves.clear();
  }
  if (curves.empty()) y_label = tr("No rows in %1 yet.").arg(QString::fromStdString((stage_dir() / "series.csv").string()));
  series_chart_->set_curves(std::move(curves), x_label, y_label);
  update_series_cursor();
}

void MainWindow::update_series_cursor() {
  if (!scene_ || !series_ || series_->rows() == 0 || !scene_->has_snapshot()) return;
  const int row = static_cast<int>(series_->row_at_step(scene_->snapshot().step));
  for (int c = 0; c < static_cast<int>(series_chart_->curves().size()); ++c) series_chart_->set_cursor(c, row);
}

int MainWindow::snapshot_index() const {
  return scene_ ? static_cast<int>(scene_->index_of(state_)) : -1;
}

void MainWindow::set_snapshot(int index) {
  state_.snapshot = index;
  redraw();
}

void MainWindow::set_field(const QString& field) {
  state_.field = field.toStdString();
  state_.colour_range.reset();  // another field, other units
  redraw();
}

void MainWindow::set_colourmap(const QString& map) {
  state_.colourmap = map.toStdString();
  redraw();
}

void MainWindow::set_colour_range(const std::optional<std::array<double, 2>>& range) {
  if (range && !((*range)[0] < (*range)[1])) return report(tr("the colour range's low end must be below its high end"));
  state_.colour_range = range;
  redraw();
}

void MainWindow::set_clip_axis(int axis) {
  state_.clip_axis = axis;
  redraw();
}

void MainWindow::set_cut_at(double fraction) {
  state_.cut_at = std::clamp(fraction, 0.0, 1.0);
  redraw();
}

void MainWindow::set_chain_threshold(const std::optional<double>& newtons) {
  if (newtons && !(*newtons >= 0.0)) return report(tr("the force chains' threshold must be 0 N or more"));
  state_.chain_threshold = newtons;
  redraw();
}

void MainWindow::set_stage(const QString& stage) {
  const std::string wanted = stage == "compression" ? "compression" : "";
  if (wanted == state_.stage && scene_) return;
  state_.stage = wanted;
  state_.snapshot = -1;
  state_.camera.reset();
  camera_touched_ = false;
  region_rows_.clear();
  open_run();
  // A triaxial run's compression is dry: a pore field there shows a grain field instead.
  if (scene_ && !status_.isEmpty() && (state_.field == "pore_pressure" || state_.field == "partition")) {
    set_field("coordination");
    if (status_.isEmpty()) statusBar()->showMessage(tr("%1 has no pore water: coloured by coordination").arg(stage), 8000);
  }
  update_region_chart();
}

void MainWindow::set_region(const std::optional<Region>& region) {
  state_.region = region;
  region_rows_.clear();
  update_region_chart();
  redraw();
}

void MainWindow::set_picked(const std::optional<long long>& id) {
  state_.picked = id;
  redraw();
}

bool MainWindow::pick_at(const QPoint& point) {
  if (!scene_) return false;
  const double ratio = view_->devicePixelRatioF();
  const auto id = scene_->pick(point.x() * ratio, (view_->height() - 1 - point.y()) * ratio);
  if (!id) {
    statusBar()->showMessage(tr("no grain there"), 3000);
    return false;
  }
  set_picked(id);
  return true;
}

// A resized view is composed again (the caption, the colour bars and the camera fit its size),
// once the resizing stops for this event loop's turn.
bool MainWindow::eventFilter(QObject* watched, QEvent* event) {
  if (watched == view_ && event->type() == QEvent::Resize && !redraw_pending_) {
    redraw_pending_ = true;
    QTimer::singleShot(0, this, [this] {
      redraw_pending_ = false;
      redraw();
    });
  } else if (watched == view_ && event->type() == QEvent::MouseButtonPress) {
    camera_touched_ = true;
    const auto* mouse = static_cast<QMouseEvent*>(event);
    if (mouse->button() == Qt::LeftButton) press_ = mouse->pos();
  } else if (watched == view_ && event->type() == QEvent::Wheel) {
    camera_touched_ = true;
  } else if (watched == view_ && event->type() == QEvent::MouseButtonRelease) {
    const auto* mouse = static_cast<QMouseEvent*>(event);
    if (mouse->button() == Qt::LeftButton && (mouse->pos() - press_).manhattanLength() <= kClickPixels)
      pick_at(mouse->pos());
  }
  return QMainWindow::eventFilter(watched, event);
}

void MainWindow::region_from_spin_boxes() {
  if (shape_->currentIndex() == 1) {
    const Region sphere = Region::sphere({1e-3 * sphere_[0]->value(), 1e-3 * sphere_[1]->value(), 1e-3 * sphere_[2]->value()},
                                         1e-3 * sphere_[3]->value());
    if (!(sphere.radius > 0.0)) return report(tr("the region's radius must be above 0"));
    return set_region(sphere);
  }
  Region box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = 1e-3 * bounds_[2 * a]->value();
    box.hi[a] = 1e-3 * bounds_[2 * a + 1]->value();
    if (!(box.lo[a] < box.hi[a])) return report(tr("the region's %1 from must be below its to").arg(QChar('x' + a)));
  }
  set_region(box);
}

bool MainWindow::compute_region_series() {
  if (!scene_ || !state_.region) {
    report(tr("set a region first"));
    return false;
  }
  std::vector<render::SnapshotEntry> entries;
  for (std::size_t i = 0; i < scene_->size(); ++i) entries.push_back(scene_->entry(i));
  try {
    region_rows_ = region_series(entries, *state_.region, [this](std::size_t done, std::size_t total) {
      statusBar()->showMessage(tr("region: snapshot %1 of %2").arg(done).arg(total));
      QApplication::processEvents(QEventLoop::ExcludeUserInputEvents);
    });
  } catch (const std::exception& e) {
    region_rows_.clear();
    report(e.what());
    return false;
  }
  statusBar()->clearMessage();
  update_region_chart();
  return true;
}

void MainWindow::update_region_chart() {
  if (region_rows_.empty())
    return region_chart_->set_curves({}, tr("eps_z"), tr("The region's p' and q' over every snapshot, beside the whole sample's: set a region, then press \"Over every snapshot\"."));
  Curve region_p{"region p'", {}, {}, QColor(31, 119, 180)}, sample_p{"sample p'", {}, {}, QColor(31, 119, 180), true};
  Curve region_q{"region q'", {}, {}, QColor(214, 39, 40)}, sample_q{"sample q'", {}, {}, QColor(214, 39, 40), true};
  for (const RegionSeriesRow& r : region_rows_) {
    for (Curve* c : {&region_p, &sample_p, &region_q, &sample_q}) c->x.push_back(r.axial_strain);
    region_p.y.push_back(r.region.p_eff);
    sample_p.y.push_back(r.sample.p_eff);
    region_q.y.push_back(r.region.q_eff);
    sample_q.y.push_back(r.sample.q_eff);
  }
  for (Curve* c : {&region_p, &sample_p, &region_q, &sample_q}) c->cursor = snapshot_index();
  region_chart_->set_curves({region_p, sample_p, region_q, sample_q}, tr("eps_z"), tr("stress (Pa)"));
}

bool MainWindow::save_region_series(const QString& csv) {
  if (region_rows_.empty() && !compute_region_series()) return false;
  return save(csv, [&] { write_region_series(region_rows_, csv.toStdString()); });
}

bool MainWindow::refresh_run() {
  if (!scene_) {
    open_run();
    return scene_ != nullptr;
  }
  bool grew = false;
  try {
    grew = scene_->refresh();
  } catch (const std::exception& e) {
    report(e.what());
    return false;
  }
  if (!grew) return false;
  if (follow_->isChecked()) state_.snapshot = -1;
  read_series();
  redraw();
  return true;
}

void MainWindow::set_follow_newest(bool on) { follow_->setChecked(on); }

void MainWindow::step_play() {
  if (!scene_) return;
  const int next = snapshot_index() + 1;
  if (next >= snapshot_count()) {
    play_->setChecked(false);
    return;
  }
  set_snapshot(next);
}

// Keeps the user's camera from one snapshot to the next; a failure keeps the last good view.
void MainWindow::redraw() {
  if (!scene_) return;
  if (camera_touched_)
    if (const auto camera = scene_->camera()) state_.camera = camera;
  try {
    scene_->show(state_, window_, std::max(view_->width(), 320), std::max(view_->height(), 240));
    measures_ = state_.region ? std::optional(measure_region(scene_->snapshot(), *state_.region)) : std::nullopt;
    grain_ = state_.picked ? describe_grain(scene_->snapshot(), *state_.picked) : std::nullopt;
    status_.clear();
    statusBar()->clearMessage();
  } catch (const std::exception& e) {
    measures_.reset();
    grain_.reset();
    report(e.what());
  }
  region_widget_->show(state_.region, scene_->sample_renderer());
  update_time_controls();
  update_region_panel();
  update_series_cursor();
  for (int c = 0; c < static_cast<int>(region_chart_->curves().size()); ++c) region_chart_->set_cursor(c, snapshot_index());
  grain_label_->setText(grain_text());
  window_->Render();
  view_->update();
}

void MainWindow::update_time_controls() {
  updating_ = true;
  slider_->setRange(0, snapshot_count() - 1);
  slider_->setValue(snapshot_index());
  field_->setCurrentText(QString::fromStdString(state_.field));
  colourmap_->setCurrentText(QString::fromStdString(state_.colourmap));
  fix_range_->setChecked(state_.colour_range.has_value());
  const std::array<double, 2> range = state_.colour_range ? *state_.colour_range : scene_->field_range();
  for (int k = 0; k < 2; ++k) {
    range_[k]->setValue(range[k]);
    range_[k]->setEnabled(state_.colour_range.has_value());
  }
  clip_->setCurrentIndex(state_.clip_axis < 0 ? 3 : state_.clip_axis);
  cut_at_->setValue(static_cast<int>(std::lround(1000.0 * state_.cut_at)));
  cut_at_->setEnabled(state_.clip_axis >= 0);
  chains_->setValue(state_.chain_threshold ? *state_.chain_threshold : -1.0);
  chains_->setToolTip(tr("drawn now: |force| >= %1 N").arg(scene_->chain_threshold()));
  time_label_->setText(time_text());
  updating_ = false;
}

QString MainWindow::time_text() const {
  if (!scene_ || !scene_->has_snapshot()) return {};
  const render::SnapshotData& s = scene_->snapshot();
  return tr("snapshot %1 of %2: t = %3 s, step %4, eps_z = %5")
      .arg(snapshot_index() + 1).arg(snapshot_count()).arg(number(s.time)).arg(s.step).arg(number(s.axial_strain));
}

void MainWindow::update_region_panel() {
  updating_ = true;
  region_group_->setChecked(state_.region.has_value());
  if (state_.region) {
    const Region& r = *state_.region;
    shape_->setCurrentIndex(r.shape == Region::Shape::sphere ? 1 : 0);
    for (int a = 0; a < 3; ++a) {
      bounds_[2 * a]->setValue(1e3 * r.lo[a]);
      bounds_[2 * a + 1]->setValue(1e3 * r.hi[a]);
      sphere_[a]->setValue(1e3 * r.centre[a]);
    }
    sphere_[3]->setValue(1e3 * r.radius);
  }
  shape_pages_->setCurrentIndex(shape_->currentIndex());
  region_label_->setText(region_text());
  updating_ = false;
}

QString MainWindow::region_text() const { return measures_ ? describe(*measures_) : QString(); }

QString MainWindow::grain_text() const {
  if (!state_.picked) return tr("Click a grain to pick it.");
  if (!grain_) return tr("grain %1: not in this snapshot").arg(*state_.picked);
  return describe(*grain_);
}

QSize MainWindow::view_size() const { return view_->size(); }

QWidget* MainWindow::view_widget() const { return view_; }

// The widget's handles stay out of the picture: a screenshot is the headless view's.
bool MainWindow::save_screenshot(const QString& png) {
  region_widget_->hide();
  const bool saved = save(png, [&] {
    window_->Render();
    render::write_png(window_, png.toStdString());
  });
  region_widget_->show(state_.region, scene_ ? scene_->sample_renderer() : nullptr);
  window_->Render();
  return saved;
}

// The camera as it is now goes into the file (it reopens this very view).
bool MainWindow::save_state(const QString& file) {
  ViewState saved = state_;
  if (scene_)
    if (const auto camera = scene_->camera()) saved.camera = camera;
  return save(file, [&] { write_view_state(saved, file.toStdString()); });
}

// A failed write is reported naming the file; a good one says so for a while.
bool MainWindow::save(const QString& file, const std::function<void()>& write) {
  try {
    write();
  } catch (const std::exception& e) {
    report(e.what());
    return false;
  }
  statusBar()->showMessage(tr("saved %1").arg(file), 5000);
  return true;
}

void MainWindow::report(const QString& message) {
  status_ = message;
  statusBar()->showMessage(message);
  std::fprintf(stderr, "quicksand view: %s\n", message.toLocal8Bit().constData());
}

}  // namespace quicksand::gui
