// The viewer's real window driven by Qt Test on a run made from tests/data/tiny_pore.toml (2000
// grains with pore water, three snapshots): the slider shows a snapshot's time, step and strain;
// the region panel's numbers are those of the plugin's filters on the same snapshot and box; a
// run still writing gains snapshots; a folder with no run and a broken snapshot are reported in
// the status bar and the window stays usable; a saved view state reopens the same view, and the
// headless screenshot of it matches the window's own.
#include <QApplication>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>
#include <QtTest/QtTest>
#include <vtkBox.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkQuicksandCoordination.h>
#include <vtkQuicksandStress.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "gui/main_window.hpp"
#include "render/run_reader.hpp"

namespace fs = std::filesystem;
using quicksand::gui::MainWindow;
using quicksand::gui::RegionBox;

namespace {

const fs::path kRun = QUICKSAND_VIEWER_RUN;
const fs::path kLongRun = QUICKSAND_VIEWER_LONG_RUN;  // reliability.memory_flat's, 16 snapshots

double resident_mb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1.0;
}

double field(vtkAlgorithm* filter, const char* name) {
  return filter->GetOutputDataObject(0)->GetFieldData()->GetArray(name)->GetComponent(0, 0);
}

bool close(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b)); }

std::string text_of(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// run.pvd listing only its first n snapshots (a run still writing), written as the run does.
void write_pvd_prefix(const fs::path& from, const fs::path& to, int n) {
  const std::string text = text_of(from);
  std::string out;
  std::istringstream lines(text);
  int kept = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.find("<DataSet") != std::string::npos && kept++ >= n) continue;
    out += line + "\n";
  }
  std::ofstream(to.string() + ".partial") << out;
  fs::rename(to.string() + ".partial", to);
}

// Mean absolute difference of two PNG files' RGB values, 0-255; -1 when the sizes differ.
double png_difference(const fs::path& a, const fs::path& b) {
  vtkNew<vtkPNGReader> ra, rb;
  ra->SetFileName(a.c_str());
  rb->SetFileName(b.c_str());
  ra->Update();
  rb->Update();
  vtkImageData* ia = ra->GetOutput();
  vtkImageData* ib = rb->GetOutput();
  int da[3], db[3];
  ia->GetDimensions(da);
  ib->GetDimensions(db);
  if (da[0] != db[0] || da[1] != db[1]) return -1.0;
  vtkDataArray* pa = ia->GetPointData()->GetScalars();
  vtkDataArray* pb = ib->GetPointData()->GetScalars();
  double sum = 0.0;
  const vtkIdType n = pa->GetNumberOfTuples();
  for (vtkIdType i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) sum += std::abs(pa->GetComponent(i, c) - pb->GetComponent(i, c));
  return sum / (3.0 * static_cast<double>(n));
}

}  // namespace

class ViewerTest : public QObject {
  Q_OBJECT

 private slots:
  void opensAtTheNewestSnapshot() {
    MainWindow w(kRun);
    w.show();
    QCOMPARE(w.snapshot_count(), 3);
    QCOMPARE(w.snapshot_index(), 2);
    QVERIFY2(w.status_text().isEmpty(), qPrintable(w.status_text()));
    QVERIFY2(w.time_text().contains("step 200"), qPrintable(w.time_text()));
  }

  void sliderShowsTheSnapshot() {
    MainWindow w(kRun);
    w.show();
    w.set_snapshot(1);
    QCOMPARE(w.snapshot_index(), 1);
    QVERIFY2(w.time_text().contains("snapshot 2 of 3") && w.time_text().contains("step 100"),
             qPrintable(w.time_text()));
    w.set_field("partition");
    w.set_clip_axis(2);
    QVERIFY2(w.status_text().isEmpty(), qPrintable(w.status_text()));
    QCOMPARE(QString::fromStdString(w.state().field), QString("partition"));
  }

  // The panel against vtkQuicksandStress / vtkQuicksandCoordination on the same snapshot and box.
  void regionPanelIsTheFilters() {
    MainWindow w(kRun);
    w.show();
    w.set_snapshot(1);
    const auto entries = quicksand::render::read_run_collection(kRun);
    const auto snap = quicksand::render::read_snapshot(entries[1].vtm);
    // Off the centre and not cubic, so that a swapped axis or bound would show.
    RegionBox box = quicksand::gui::central_box(snap, 0.5);
    box.hi[0] += 1e-3;
    box.lo[2] -= 0.5e-3;
    w.set_region(box);
    QVERIFY(w.region_measures().has_value());
    const auto& m = *w.region_measures();

    vtkNew<vtkBox> region;
    region->SetBounds(box.lo[0], box.hi[0], box.lo[1], box.hi[1], box.lo[2], box.hi[2]);
    vtkNew<vtkQuicksandStress> stress;
    stress->SetInputData(snap.contacts);
    stress->SetImplicitFunction(region);
    stress->Update();
    vtkNew<vtkQuicksandCoordination> cn;
    cn->SetInputData(snap.grains);
    cn->SetContactsData(snap.contacts);
    cn->SetImplicitFunction(region);
    cn->Update();
    QVERIFY(close(m.p_eff, field(stress, "p_eff")));
    QVERIFY(close(m.q_eff, field(stress, "q_eff")));
    QVERIFY(close(m.contacts, field(stress, "contacts_in_region")));
    QVERIFY(close(m.cn, field(cn, "cn")));
    QVERIFY(close(m.cn_mech, field(cn, "cn_mech")));
    QVERIFY(close(m.grains, field(cn, "grains_in_region")));
    // A region that holds something, and the panel says it.
    QVERIFY(m.grains > 50 && m.contacts > 50 && m.p_eff > 100.0);
    QVERIFY2(w.region_text().contains(QString::number(m.p_eff, 'g', 6)), qPrintable(w.region_text()));
    w.set_region(std::nullopt);
    QVERIFY(!w.region_measures().has_value());
  }

  // A run still writing: run.pvd lists two snapshots, then three; following the newest moves there.
  void liveRunGainsSnapshots() {
    const fs::path live = fs::temp_directory_path() / ("quicksand-viewer-live-" + std::to_string(QCoreApplication::applicationPid()));
    fs::remove_all(live);
    fs::copy(kRun, live, fs::copy_options::recursive);
    write_pvd_prefix(kRun / "run.pvd", live / "run.pvd", 2);
    MainWindow w(live);
    w.show();
    QCOMPARE(w.snapshot_count(), 2);
    QVERIFY(!w.refresh_run());  // nothing new yet
    w.set_follow_newest(true);
    write_pvd_prefix(kRun / "run.pvd", live / "run.pvd", 3);
    QVERIFY(w.refresh_run());
    QCOMPARE(w.snapshot_count(), 3);
    QCOMPARE(w.snapshot_index(), 2);
    fs::remove_all(live);
  }

  // Bad input: the message names the file, the window stays open and usable.
  void badInputIsReported() {
    MainWindow none("/nonexistent/quicksand-run");
    none.show();
    QVERIFY2(none.status_text().contains("/nonexistent/quicksand-run: not a directory: expected a run directory"),
             qPrintable(none.status_text()));
    QCOMPARE(none.snapshot_count(), 0);
    QVERIFY(!none.refresh_run());

    const fs::path broken = fs::temp_directory_path() / ("quicksand-viewer-broken-" + std::to_string(QCoreApplication::applicationPid()));
    fs::remove_all(broken);
    fs::copy(kRun, broken, fs::copy_options::recursive);
    const auto entries = quicksand::render::read_run_collection(broken);
    const fs::path grains = entries[1].vtm.parent_path() / entries[1].vtm.stem() / "grains.vtp";
    std::ofstream(grains, std::ios::trunc) << "not a VTK file";
    MainWindow w(broken);
    w.show();
    QVERIFY2(w.status_text().isEmpty(), qPrintable(w.status_text()));
    w.set_snapshot(1);
    QVERIFY2(w.status_text().contains(QString::fromStdString(grains.string())), qPrintable(w.status_text()));
    w.set_snapshot(0);  // the good snapshots still show
    QVERIFY2(w.status_text().isEmpty(), qPrintable(w.status_text()));
    QCOMPARE(w.snapshot_index(), 0);
    fs::remove_all(broken);
  }

  // Playing through every snapshot of a 16-snapshot wet run three times: the resident memory after
  // the third pass within 5 MB of the first's (a frame or a snapshot kept per redraw grows it).
  void memoryStaysFlatOverEverySnapshot() {
    MainWindow w(kLongRun);
    w.show();
    QVERIFY2(w.snapshot_count() >= 10, qPrintable(w.status_text()));
    w.set_region(quicksand::gui::central_box(quicksand::render::read_snapshot(
                                                 quicksand::render::read_run_collection(kLongRun)[0].vtm),
                                             0.5));
    double after[3];
    for (double& mb : after) {
      for (int i = 0; i < w.snapshot_count(); ++i) {
        w.set_snapshot(i);
        QCoreApplication::processEvents();
      }
      mb = resident_mb();
    }
    qInfo("resident memory after each pass: %.1f, %.1f, %.1f MB", after[0], after[1], after[2]);
    QVERIFY2(w.status_text().isEmpty(), qPrintable(w.status_text()));
    QVERIFY2(after[2] - after[0] <= 5.0, qPrintable(QString("grew by %1 MB").arg(after[2] - after[0])));
  }

  // Save the state, reopen it: the same view; the headless screenshot of it equals the window's.
  void savedStateReopensTheView() {
    const fs::path dir = fs::temp_directory_path() / ("quicksand-viewer-state-" + std::to_string(QCoreApplication::applicationPid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const QString state = QString::fromStdString((dir / "view.json").string());
    const RegionBox box = quicksand::gui::central_box(
        quicksand::render::read_snapshot(quicksand::render::read_run_collection(kRun)[1].vtm), 0.4);
    {
      MainWindow w(kRun);
      w.resize(900, 700);
      w.show();
      w.set_snapshot(1);
      w.set_field("coordination");
      w.set_region(box);
      QVERIFY(w.save_state(state));
    }
    MainWindow again(kRun, quicksand::gui::read_view_state(state.toStdString()));
    again.resize(900, 700);
    again.show();
    QCOMPARE(again.snapshot_index(), 1);
    QCOMPARE(QString::fromStdString(again.state().field), QString("coordination"));
    QVERIFY(again.state().region == box);
    QVERIFY(again.state().camera.has_value());
    QVERIFY(again.region_measures().has_value());

    const fs::path window_png = dir / "window.png", headless_png = dir / "headless.png";
    QVERIFY(QTest::qWaitForWindowExposed(&again));
    again.set_snapshot(1);  // drawn at the exposed size
    QVERIFY(again.save_screenshot(QString::fromStdString(window_png.string())));
    const QSize size = again.view_size();
    const std::string command = std::string(QUICKSAND_BIN) + " view " + kRun.string() + " --state " +
                                state.toStdString() + " --screenshot " + headless_png.string() + " --size " +
                                std::to_string(size.width()) + "x" + std::to_string(size.height()) + " > /dev/null";
    QCOMPARE(std::system(command.c_str()), 0);
    const double difference = png_difference(window_png, headless_png);
    QVERIFY2(difference >= 0.0 && difference <= 2.0, qPrintable(QString("mean difference %1 of 255").arg(difference)));
    fs::remove_all(dir);
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  ViewerTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "viewer_test.moc"
