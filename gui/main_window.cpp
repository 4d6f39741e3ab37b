#include "gui/main_window.hpp"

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
#include <QPushButton>
#include <QSlider>
#include <QStatusBar>
#include <QToolBar>
#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>

#include <cstdio>
#include <exception>
#include <utility>

#include "render/frame.hpp"

namespace quicksand::gui {
namespace {

constexpr int kPlayMs = 300;   // one snapshot every this many ms while playing
constexpr int kLiveMs = 1000;  // run.pvd read again every this many ms
const char* const kClipNames[] = {"cut x", "cut y", "cut z", "no cut"};

QString number(double v) { return QString::number(v, 'g', 6); }

}  // namespace

MainWindow::MainWindow(std::filesystem::path run_dir, ViewState state)
    : run_dir_(std::move(run_dir)), state_(std::move(state)) {
  setWindowTitle(QString::fromStdString("Quicksand: " + run_dir_.string()));
  build_widgets();
  build_menus();
  connect(&play_timer_, &QTimer::timeout, this, &MainWindow::step_play);
  connect(&live_timer_, &QTimer::timeout, this, [this] { refresh_run(); });
  live_timer_.start(kLiveMs);
  open_run();
}

MainWindow::~MainWindow() = default;

void MainWindow::build_widgets() {
  view_ = new QVTKOpenGLNativeWidget(this);
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  view_->setRenderWindow(window);
  window_ = window;
  setCentralWidget(view_);

  auto* time_bar = new QToolBar(tr("Time"), this);
  play_ = new QPushButton(tr("Play"), time_bar);
  play_->setCheckable(true);
  slider_ = new QSlider(Qt::Horizontal, time_bar);
  slider_->setMinimumWidth(300);
  time_label_ = new QLabel(time_bar);
  follow_ = new QCheckBox(tr("follow the newest"), time_bar);
  time_bar->addWidget(play_);
  time_bar->addWidget(slider_);
  time_bar->addWidget(time_label_);
  time_bar->addWidget(follow_);
  addToolBar(Qt::BottomToolBarArea, time_bar);
  connect(slider_, &QSlider::valueChanged, this, [this](int v) { if (!updating_) set_snapshot(v); });
  connect(play_, &QPushButton::toggled, this, [this](bool on) { on ? play_timer_.start(kPlayMs) : play_timer_.stop(); });

  auto* panel = new QWidget(this);
  auto* layout = new QVBoxLayout(panel);
  auto* shown = new QFormLayout;
  field_ = new QComboBox(panel);
  for (const char* f : render::kFields) field_->addItem(f);
  clip_ = new QComboBox(panel);
  for (const char* c : kClipNames) clip_->addItem(c);
  shown->addRow(tr("colour by"), field_);
  shown->addRow(tr("view"), clip_);
  layout->addLayout(shown);
  connect(field_, &QComboBox::currentTextChanged, this, [this](const QString& f) { if (!updating_) set_field(f); });
  connect(clip_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int i) { if (!updating_) set_clip_axis(i == 3 ? -1 : i); });

  region_group_ = new QGroupBox(tr("Region (box, mm)"), panel);
  region_group_->setCheckable(true);
  region_group_->setChecked(false);
  auto* bounds = new QFormLayout(region_group_);
  const char* const names[] = {"x from", "x to", "y from", "y to", "z from", "z to"};
  for (int k = 0; k < 6; ++k) {
    bounds_[k] = new QDoubleSpinBox(region_group_);
    bounds_[k]->setDecimals(3);
    bounds_[k]->setRange(-1e6, 1e6);
    bounds_[k]->setSingleStep(0.5);
    bounds->addRow(tr(names[k]), bounds_[k]);
    connect(bounds_[k], qOverload<double>(&QDoubleSpinBox::valueChanged), this,
            [this](double) { if (!updating_) region_from_spin_boxes(); });
  }
  region_label_ = new QLabel(region_group_);
  region_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  bounds->addRow(region_label_);
  layout->addWidget(region_group_);
  layout->addStretch();
  connect(region_group_, &QGroupBox::toggled, this, [this](bool on) {
    if (updating_) return;
    if (!on) return set_region(std::nullopt);
    if (scene_ && !state_.region) return set_region(central_box(scene_->snapshot(), 0.5));
    region_from_spin_boxes();
  });
  auto* dock = new QDockWidget(tr("View and region"), this);
  dock->setWidget(panel);
  addDockWidget(Qt::RightDockWidgetArea, dock);
  resize(1200, 800);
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

// A folder with no run yet (or a broken run.pvd) leaves the window open: the live timer tries again.
void MainWindow::open_run() {
  try {
    scene_ = std::make_unique<ViewerScene>(run_dir_);
  } catch (const std::exception& e) {
    report(e.what());
    return;
  }
  redraw();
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
  redraw();
}

void MainWindow::set_clip_axis(int axis) {
  state_.clip_axis = axis;
  redraw();
}

void MainWindow::set_region(const std::optional<RegionBox>& box) {
  state_.region = box;
  redraw();
}

void MainWindow::region_from_spin_boxes() {
  RegionBox box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = 1e-3 * bounds_[2 * a]->value();
    box.hi[a] = 1e-3 * bounds_[2 * a + 1]->value();
    if (!(box.lo[a] < box.hi[a])) return report(tr("the region's %1 from must be below its to").arg(QChar('x' + a)));
  }
  set_region(box);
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
  if (const auto camera = scene_->camera()) state_.camera = camera;
  try {
    scene_->show(state_, window_, std::max(view_->width(), 320), std::max(view_->height(), 240));
    measures_ = state_.region ? std::optional(measure_region(scene_->snapshot(), *state_.region)) : std::nullopt;
    status_.clear();
    statusBar()->clearMessage();
  } catch (const std::exception& e) {
    measures_.reset();
    report(e.what());
  }
  update_time_controls();
  update_region_panel();
  window_->Render();
  view_->update();
}

void MainWindow::update_time_controls() {
  updating_ = true;
  slider_->setRange(0, snapshot_count() - 1);
  slider_->setValue(snapshot_index());
  field_->setCurrentText(QString::fromStdString(state_.field));
  clip_->setCurrentIndex(state_.clip_axis < 0 ? 3 : state_.clip_axis);
  time_label_->setText(time_text());
  updating_ = false;
}

QString MainWindow::time_text() const {
  if (!scene_) return {};
  const render::SnapshotData& s = scene_->snapshot();
  return tr("snapshot %1 of %2: t = %3 s, step %4, eps_z = %5")
      .arg(snapshot_index() + 1).arg(snapshot_count()).arg(number(s.time)).arg(s.step).arg(number(s.axial_strain));
}

void MainWindow::update_region_panel() {
  updating_ = true;
  region_group_->setChecked(state_.region.has_value());
  if (state_.region)
    for (int a = 0; a < 3; ++a) {
      bounds_[2 * a]->setValue(1e3 * state_.region->lo[a]);
      bounds_[2 * a + 1]->setValue(1e3 * state_.region->hi[a]);
    }
  region_label_->setText(region_text());
  updating_ = false;
}

QString MainWindow::region_text() const {
  if (!measures_) return {};
  const RegionMeasures& m = *measures_;
  QString text = tr("p' = %1 Pa\nq' = %2 Pa\nCn = %3, mechanical Cn = %4\n%5 grains, %6 contacts\n"
                    "effective stress (Pa):")
                     .arg(number(m.p_eff)).arg(number(m.q_eff)).arg(number(m.cn)).arg(number(m.cn_mech))
                     .arg(m.grains).arg(m.contacts);
  for (int r = 0; r < 3; ++r)
    text += "\n  " + number(m.stress[3 * r]) + "  " + number(m.stress[3 * r + 1]) + "  " + number(m.stress[3 * r + 2]);
  return text;
}

QSize MainWindow::view_size() const { return view_->size(); }

bool MainWindow::save_screenshot(const QString& png) {
  try {
    window_->Render();
    render::write_png(window_, png.toStdString());
  } catch (const std::exception& e) {
    report(e.what());
    return false;
  }
  statusBar()->showMessage(tr("saved %1").arg(png), 5000);
  return true;
}

bool MainWindow::save_state(const QString& file) {
  if (scene_) {
    if (const auto camera = scene_->camera()) state_.camera = camera;
  }
  try {
    write_view_state(state_, file.toStdString());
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
