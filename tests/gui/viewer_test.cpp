// The viewer's real window driven by Qt Test on a run made from tests/data/tiny_pore.toml (2000
// grains with pore water, three snapshots): the slider shows a snapshot's time, step and strain;
// the region panel's numbers are those of the plugin's filters on the same snapshot and box or
// sphere, also after a drag of the region's widget and over every snapshot; a click picks the
// grain drawn there; the series chart's cursor sits on the snapshot's row; a fixed colour range
// stays over time; a triaxial run shows both stages; a run still writing gains snapshots; a
// folder with no run and a broken snapshot are reported in the status bar and the window stays
// usable; a saved view state reopens the same view, and the headless screenshot of it matches
// the window's own.
#include <QApplication>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>
#include <QtTest/QtTest>
#include <vtkBox.h>
#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkIdList.h>
#include <vtkRenderer.h>
#include <vtkSphere.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkQuicksandCoordination.h>
#include <vtkQuicksandPoreWater.h>
#include <vtkQuicksandStress.h>

#include <malloc.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "gui/main_window.hpp"
#include "gui/region_widget.hpp"
#include "gui/series_chart.hpp"
#include "render/run_reader.hpp"
#include "render/series_reader.hpp"

namespace fs = std::filesystem;
using quicksand::gui::MainWindow;
using quicksand::gui::Region;

namespace {

const fs::path kRun = QUICKSAND_VIEWER_RUN;
const fs::path kLongRun = QUICKSAND_VIEWER_LONG_RUN;  // reliability.memory_flat's, 16 snapshots
const fs::path kTriaxialRun = QUICKSAND_VIEWER_TRIAXIAL_RUN;  // tests/data/view_triaxial.toml's

quicksand::render::SnapshotData snapshot_of(const fs::path& run, int index) {
  return quicksand::render::read_snapshot(quicksand::render::read_run_collection(run).at(index).vtm);
}

// The plugin's filters on a snapshot and an implicit function, as a ParaView user would apply them.
struct Filtered {
  vtkNew<vtkQuicksandStress> stress;
  vtkNew<vtkQuicksandCoordination> cn;
  Filtered(const quicksand::render::SnapshotData& snap, vtkImplicitFunction* region) {
    stress->SetInputData(snap.contacts);
    stress->SetImplicitFunction(region);
    stress->Update();
    cn->SetInputData(snap.grains);
    cn->SetContactsData(snap.contacts);
    cn->SetImplicitFunction(region);
    cn->Update();
  }
};

// The process's anonymous resident memory once the allocator has handed its free pages back
// (malloc_trim): what is live, not what the arenas of the reading threads happen to keep.
double resident_mb() {
  malloc_trim(0);
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("RssAnon:", 0) == 0) return std::stod(line.substr(8)) / 1024.0;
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

  // The panel against vtkQuicksandStress / vtkQuicksandCoordination on the same snapshot and box
  // (a guard of the plumbing: the panel runs those filters; their sums are verified by hand).
  void regionPanelIsTheFilters() {
    MainWindow w(kRun);
    w.show();
    w.set_snapshot(1);
    const auto entries = quicksand::render::read_run_collection(kRun);
    const auto snap = quicksand::render::read_snapshot(entries[1].vtm);
    // Off the centre and not cubic, so that a swapped axis or bound would show.
    Region box = quicksand::gui::central_region(snap, Region::Shape::box, 0.5);
    box.hi[0] += 1e-3;
    box.lo[2] -= 0.5e-3;
    w.set_region(box);
    QVERIFY(w.region_measures().has_value());
    const auto& m = *w.region_measures();

    vtkNew<vtkBox> region;
    region->SetBounds(box.lo[0], box.hi[0], box.lo[1], box.hi[1], box.lo[2], box.hi[2]);
    Filtered filtered(snap, region);
    vtkQuicksandStress* stress = filtered.stress;
    vtkQuicksandCoordination* cn = filtered.cn;
    QVERIFY(close(m.p_eff, field(stress, "p_eff")));
    QVERIFY(close(m.q_eff, field(stress, "q_eff")));
    QVERIFY(close(m.contacts, field(stress, "contacts_in_region")));
    QVERIFY(close(m.cn, field(cn, "cn")));
    QVERIFY(close(m.cn_mech, field(cn, "cn_mech")));
    QVERIFY(close(m.grains, field(cn, "grains_in_region")));
    vtkNew<vtkQuicksandPoreWater> water;
    water->SetInputData(snap.pores);
    water->SetImplicitFunction(region);
    water->Update();
    QVERIFY(m.water.has_value());
    QVERIFY(close(m.water->pore_pressure, field(water, "pore_pressure_mean")));
    QVERIFY(close(m.water->volumetric_strain, field(water, "volumetric_strain")));
    QVERIFY(m.water->cells > 100);
    // A region that holds something, and the panel says it.
    QVERIFY(m.grains > 50 && m.contacts > 50 && m.p_eff > 100.0);
    QVERIFY2(w.region_text().contains(QString::number(m.p_eff, 'g', 6)), qPrintable(w.region_text()));
    w.set_region(std::nullopt);
    QVERIFY(!w.region_measures().has_value());
  }

  // A sphere, and a drag of the region's 3D widget: the panel follows, and its numbers are the
  // filters' on the region the widget now holds (1e-12), which is where the drag ended.
  void draggedRegionIsTheFilters() {
    MainWindow w(kRun);
    w.show();
    const auto snap = snapshot_of(kRun, 2);
    const Region sphere = quicksand::gui::central_region(snap, Region::Shape::sphere, 0.6);
    w.set_region(sphere);
    QVERIFY(w.region_widget().region() == sphere);
    Region moved = sphere;
    moved.centre[0] += 1e-3;
    moved.radius *= 0.8;
    w.region_widget().drag_to(moved);
    QVERIFY(w.state().region && w.state().region->shape == Region::Shape::sphere);
    QVERIFY(std::abs(w.state().region->centre[0] - moved.centre[0]) < 1e-12 &&
            std::abs(w.state().region->radius - moved.radius) < 1e-12);
    vtkNew<vtkSphere> ball;
    ball->SetCenter(w.state().region->centre.data());
    ball->SetRadius(w.state().region->radius);
    Filtered in_sphere(snap, ball);
    const auto& m = *w.region_measures();
    QVERIFY(close(m.p_eff, field(in_sphere.stress, "p_eff")) && close(m.q_eff, field(in_sphere.stress, "q_eff")));
    QVERIFY(close(m.cn, field(in_sphere.cn, "cn")) && close(m.grains, field(in_sphere.cn, "grains_in_region")));
    QVERIFY(m.grains > 20 && m.p_eff > 100.0);

    Region box = quicksand::gui::central_region(snap, Region::Shape::box, 0.5);
    w.set_region(box);
    box.lo[1] += 1e-3;
    box.hi[2] += 0.5e-3;
    w.region_widget().drag_to(box);
    const Region held = *w.state().region;
    for (int a = 0; a < 3; ++a) QVERIFY(std::abs(held.lo[a] - box.lo[a]) < 1e-12 && std::abs(held.hi[a] - box.hi[a]) < 1e-12);
    vtkNew<vtkBox> cuboid;
    cuboid->SetBounds(held.lo[0], held.hi[0], held.lo[1], held.hi[1], held.lo[2], held.hi[2]);
    Filtered in_box(snap, cuboid);
    QVERIFY(close(w.region_measures()->p_eff, field(in_box.stress, "p_eff")));
    QVERIFY(close(w.region_measures()->cn_mech, field(in_box.cn, "cn_mech")));
  }

  // A click on a grain picks the grain drawn there: the frontmost drawn grain, clicked at its
  // centre, is the one nothing drawn can hide. Its panel counts its contacts and pore cells as the
  // files hold them; the pick stays through time; a drag or a click on the background picks nothing.
  void clickPicksTheGrainDrawnThere() {
    MainWindow w(kRun);
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.set_snapshot(2);
    vtkRenderer* renderer = w.scene()->sample_renderer();
    vtkPolyData* shown = w.scene()->grains_shown();
    double eye[3], focus[3];
    renderer->GetActiveCamera()->GetPosition(eye);
    renderer->GetActiveCamera()->GetFocalPoint(focus);
    const double dn = std::sqrt(std::pow(eye[0] - focus[0], 2) + std::pow(eye[1] - focus[1], 2) + std::pow(eye[2] - focus[2], 2));
    vtkIdType front = -1;
    double best = -1e300;
    for (vtkIdType k = 0; k < shown->GetNumberOfPoints(); ++k) {
      const double* p = shown->GetPoint(k);
      const double height = ((p[0] - focus[0]) * (eye[0] - focus[0]) + (p[1] - focus[1]) * (eye[1] - focus[1]) +
                             (p[2] - focus[2]) * (eye[2] - focus[2])) / dn +
                            shown->GetPointData()->GetArray("radius")->GetTuple1(k);
      if (height > best) best = height, front = k;
    }
    const long long id = static_cast<long long>(shown->GetPointData()->GetArray("id")->GetTuple1(front));
    const double* centre = shown->GetPoint(front);
    renderer->SetWorldPoint(centre[0], centre[1], centre[2], 1.0);
    renderer->WorldToDisplay();
    const double* d = renderer->GetDisplayPoint();
    const double ratio = w.view_widget()->devicePixelRatioF();
    const QPoint at(static_cast<int>(std::lround(d[0] / ratio)), w.view_widget()->height() - 1 - static_cast<int>(std::lround(d[1] / ratio)));

    QTest::mousePress(w.view_widget(), Qt::LeftButton, {}, at);
    QTest::mouseMove(w.view_widget(), at + QPoint(60, 0));
    QTest::mouseRelease(w.view_widget(), Qt::LeftButton, {}, at + QPoint(60, 0));
    QVERIFY(!w.state().picked);  // a drag turns the view
    w.set_snapshot(2);  // the turned camera is kept; put the frame's back
    w.set_clip_axis(1);
    QTest::mouseClick(w.view_widget(), Qt::LeftButton, {}, QPoint(3, 3));
    QVERIFY(!w.state().picked);  // the background
    QTest::mouseClick(w.view_widget(), Qt::LeftButton, {}, at);
    QVERIFY2(w.state().picked == id, qPrintable(QString("picked %1, expected %2").arg(w.state().picked.value_or(-1)).arg(id)));
    QVERIFY2(w.grain_text().startsWith(QString("grain %1\n").arg(id)), qPrintable(w.grain_text()));

    const auto snap = snapshot_of(kRun, 2);
    const auto& g = *w.grain_report();
    int contacts = 0;
    for (vtkIdType k = 0; k < snap.contacts->GetNumberOfCells(); ++k)
      contacts += snap.contacts->GetCellData()->GetArray("id_i")->GetTuple1(k) == id ||
                  snap.contacts->GetCellData()->GetArray("id_j")->GetTuple1(k) == id;
    QCOMPARE(static_cast<int>(g.contacts.size()), contacts);
    int cells = 0;
    for (vtkIdType c = 0; c < snap.pores->GetNumberOfCells(); ++c) {
      vtkNew<vtkIdList> points;
      snap.pores->GetCellPoints(c, points);
      for (vtkIdType p = 0; p < points->GetNumberOfIds(); ++p)
        cells += snap.grains->GetPointData()->GetArray("id")->GetTuple1(points->GetId(p)) == id;
    }
    QVERIFY(cells > 0);
    QCOMPARE(g.pore_cells, cells);
    w.set_snapshot(0);  // the pick stays
    QVERIFY(w.grain_report().has_value() && w.grain_report()->id == id);
  }

  // The run's series chart: series.csv's columns, the cursor on the row of the snapshot's step.
  void seriesChartMarksTheSnapshot() {
    MainWindow w(kRun);
    w.show();
    w.set_snapshot(1);
    const auto series = quicksand::render::read_series(kRun / "series.csv");
    const auto& curves = w.series_chart().curves();
    QCOMPARE(curves.size(), std::size_t{2});
    QVERIFY(curves[0].x == series.column("p_eff") && curves[0].y == series.column("q_eff"));
    QVERIFY(curves[1].x == series.column("p") && curves[1].y == series.column("q"));
    QVERIFY(curves[0].cursor >= 0);
    QCOMPARE(series.column("step")[curves[0].cursor], double(snapshot_of(kRun, 1).step));
    w.set_series_plot(2);
    QVERIFY(w.series_chart().curves()[0].y == series.column("u_b"));
    const QImage image = const_cast<quicksand::gui::SeriesChart&>(w.series_chart()).grab().toImage();
    int drawn = 0;
    for (int y = 0; y < image.height(); ++y)
      for (int x = 0; x < image.width(); ++x) drawn += image.pixelColor(x, y) != Qt::white;
    QVERIFY2(drawn > 500, qPrintable(QString("%1 pixels drawn").arg(drawn)));
  }

  // The region over every snapshot: each row the filters' on that snapshot, region and whole
  // sample; saved as CSV with every digit.
  void regionOverEverySnapshotIsTheFilters() {
    MainWindow w(kRun);
    w.show();
    const Region box = quicksand::gui::central_region(snapshot_of(kRun, 0), Region::Shape::box, 0.5);
    w.set_region(box);
    QVERIFY2(w.compute_region_series(), qPrintable(w.status_text()));
    const auto& rows = w.region_rows();
    QCOMPARE(static_cast<int>(rows.size()), w.snapshot_count());
    vtkNew<vtkBox> cuboid;
    cuboid->SetBounds(box.lo[0], box.hi[0], box.lo[1], box.hi[1], box.lo[2], box.hi[2]);
    const auto series = quicksand::render::read_series(kRun / "series.csv");
    for (int i = 0; i < w.snapshot_count(); ++i) {
      const auto snap = snapshot_of(kRun, i);
      Filtered in_box(snap, cuboid), whole(snap, nullptr);
      QCOMPARE(rows[i].step, snap.step);
      QVERIFY(close(rows[i].region.p_eff, field(in_box.stress, "p_eff")));
      QVERIFY(close(rows[i].region.cn, field(in_box.cn, "cn")));
      QVERIFY(close(rows[i].sample.p_eff, field(whole.stress, "p_eff")));
      QVERIFY(close(rows[i].sample.q_eff, field(whole.stress, "q_eff")));
      // The whole sample's water against the engine's bulk pore pressure at that step:
      // u_b V_box = sum u V over the cells (the filter's mean times its volume) + u_L V_L.
      const std::size_t row = series.row_at_step(snap.step);
      QCOMPARE(series.column("step")[row], double(snap.step));
      const double* size = snap.pores->GetFieldData()->GetArray("box_size")->GetTuple3(0);
      const double* layer = snap.pores->GetFieldData()->GetArray("boundary_layer")->GetTuple3(0);
      const double bulk = (rows[i].sample.water->pore_pressure * rows[i].sample.water->volume + layer[0] * layer[1]) /
                          (size[0] * size[1] * size[2]);
      const double u_b = series.column("u_b")[row];
      QVERIFY2(std::abs(bulk - u_b) <= 1e-9 * std::max(1.0, std::abs(u_b)),
               qPrintable(QString("snapshot %1: %2 from the cells, u_b %3").arg(i).arg(bulk, 0, 'g', 17).arg(u_b, 0, 'g', 17)));
    }
    QCOMPARE(w.region_chart().curves().size(), std::size_t{4});
    const fs::path csv = fs::temp_directory_path() / ("quicksand-viewer-region-" + std::to_string(QCoreApplication::applicationPid()) + ".csv");
    QVERIFY(w.save_region_series(QString::fromStdString(csv.string())));
    const auto saved = quicksand::render::read_series(csv);
    QCOMPARE(saved.rows(), rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      QCOMPARE(saved.column("p_eff")[i], rows[i].region.p_eff);
      QCOMPARE(saved.column("sample_q_eff")[i], rows[i].sample.q_eff);
      QCOMPARE(saved.column("step")[i], double(rows[i].step));
    }
    fs::remove(csv);
  }

  // A fixed colour range holds over every snapshot and is dropped for another field.
  void colourRangeFixedOverTime() {
    MainWindow w(kRun);
    w.show();
    w.set_snapshot(1);
    const auto own1 = w.scene()->field_range();
    w.set_snapshot(2);
    QVERIFY(w.scene()->field_range() != own1);  // the pore pressure rises: each frame its own
    w.set_colour_range(std::array{-100.0, 5000.0});
    for (int i : {0, 1, 2}) {
      w.set_snapshot(i);
      QVERIFY(w.scene()->field_range() == (std::array{-100.0, 5000.0}));
    }
    w.set_colour_range(std::array{5.0, 1.0});
    QVERIFY2(w.status_text().contains("low end must be below"), qPrintable(w.status_text()));
    QVERIFY(w.state().colour_range == (std::array{-100.0, 5000.0}));
    w.set_field("velocity");
    QVERIFY(!w.state().colour_range);
    QCOMPARE(w.scene()->field_range()[0], 0.0);
  }

  // The cut's place and the force chains' threshold: the grains drawn lie below the cut plane
  // (fewer at 0.25 of the box than at 0.75); the chains default to the mean |force| of the
  // contacts and follow a set threshold; the other fields colour with their own ranges.
  void cutChainsAndFields() {
    MainWindow w(kRun);
    w.show();
    w.set_snapshot(2);
    const auto snap = snapshot_of(kRun, 2);
    double b[6];
    snap.walls->GetBounds(b);
    w.set_cut_at(0.25);
    const vtkIdType quarter = w.scene()->grains_shown()->GetNumberOfPoints();
    double highest = -1e300;
    for (vtkIdType k = 0; k < quarter; ++k) highest = std::max(highest, w.scene()->grains_shown()->GetPoint(k)[1]);
    QVERIFY2(highest <= b[2] + 0.25 * (b[3] - b[2]), qPrintable(QString("a grain drawn at y = %1").arg(highest)));
    w.set_cut_at(0.75);
    QVERIFY(w.scene()->grains_shown()->GetNumberOfPoints() > 2 * quarter);

    vtkDataArray* force = snap.contacts->GetCellData()->GetArray("force");
    double mean = 0.0;
    for (vtkIdType k = 0; k < force->GetNumberOfTuples(); ++k) {
      const double* f = force->GetTuple3(k);
      mean += std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) / static_cast<double>(force->GetNumberOfTuples());
    }
    QVERIFY(close(w.scene()->chain_threshold(), mean));
    w.set_chain_threshold(2.0 * mean);
    QCOMPARE(w.scene()->chain_threshold(), 2.0 * mean);
    w.set_chain_threshold(-1.0);
    QVERIFY2(w.status_text().contains("threshold must be 0 N or more"), qPrintable(w.status_text()));

    w.set_field("volumetric_strain");
    QVERIFY2(w.status_text().isEmpty(), qPrintable(w.status_text()));
    // A signed field on the default (auto) colours: cool-warm centred on 0, which the strains
    // straddle, as wide as the larger side; on viridis, the data's own range.
    const double* strain = snap.pores->GetCellData()->GetArray("volumetric_strain")->GetRange(0);
    QVERIFY(strain[0] < 0.0 && strain[1] > 0.0);
    const double half = std::max(-strain[0], strain[1]);
    QCOMPARE(w.scene()->field_range()[0], -half);
    QCOMPARE(w.scene()->field_range()[1], half);
    w.set_colourmap("viridis");
    QCOMPARE(w.scene()->field_range()[0], strain[0]);
    QCOMPARE(w.scene()->field_range()[1], strain[1]);
    w.set_colourmap("auto");
    w.set_field("radius");
    QCOMPARE(w.scene()->field_range()[1], snap.grains->GetPointData()->GetArray("radius")->GetRange(0)[1]);
    for (const char* f : quicksand::render::kFields) {
      w.set_field(f);
      QVERIFY2(w.status_text().isEmpty(), qPrintable(QString(f) + ": " + w.status_text()));
    }
  }

  // The headless view of a stored state (tests/data/viewer_state.json: sphere region, fixed
  // colour range, the cut at 0.4, a picked grain) against its stored baseline, as the render
  // test compares frames (mean absolute difference at most 2 of 255);
  // scripts/update_render_baseline.sh rewrites it on purpose only.
  void headlessViewMatchesTheBaseline() {
    const fs::path png = fs::temp_directory_path() / ("quicksand-viewer-baseline-" + std::to_string(QCoreApplication::applicationPid()) + ".png");
    const std::string command = std::string(QUICKSAND_BIN) + " view " + kRun.string() + " --state " +
                                QUICKSAND_TEST_DATA "/viewer_state.json --size 480x360 --screenshot " + png.string() + " > /dev/null";
    QCOMPARE(std::system(command.c_str()), 0);
    const double difference = png_difference(png, QUICKSAND_TEST_DATA "/viewer_state_480x360.png");
    QVERIFY2(difference >= 0.0 && difference <= 2.0, qPrintable(QString("mean difference %1 of 255").arg(difference)));
    fs::remove(png);
  }

  // A triaxial run: the shear's snapshots, and the compression's in the stage box, each with its
  // own series; a saved state keeps the stage, and the headless screenshot draws it.
  void triaxialRunShowsBothStages() {
    MainWindow w(kTriaxialRun);
    w.show();
    QCOMPARE(w.stages(), QStringList({"shear", "compression"}));
    const int shear = static_cast<int>(quicksand::render::read_run_collection(kTriaxialRun).size());
    const int compression = static_cast<int>(quicksand::render::read_run_collection(kTriaxialRun / "compression").size());
    QVERIFY(shear >= 2 && compression > shear);
    QCOMPARE(w.snapshot_count(), shear);
    w.set_stage("compression");
    QCOMPARE(w.snapshot_count(), compression);
    QCOMPARE(w.snapshot_index(), compression - 1);
    QVERIFY2(w.status_text().isEmpty(), qPrintable(w.status_text()));  // dry: a grain field shown
    QCOMPARE(QString::fromStdString(w.state().field), QString("coordination"));
    w.set_field("pore_pressure");  // asked for again: the array the stage lacks is named
    QVERIFY2(w.status_text().contains("no pores block (a dry run): cannot colour by 'pore_pressure'"), qPrintable(w.status_text()));
    w.set_field("coordination");
    QCOMPARE(w.series_chart().curves()[0].x.size(),
             quicksand::render::read_series(kTriaxialRun / "compression" / "series.csv").rows());
    const fs::path dir = fs::temp_directory_path() / ("quicksand-viewer-stage-" + std::to_string(QCoreApplication::applicationPid()));
    fs::create_directories(dir);
    QVERIFY(w.save_state(QString::fromStdString((dir / "view.json").string())));
    QCOMPARE(MainWindow(kTriaxialRun, quicksand::gui::read_view_state(dir / "view.json")).snapshot_count(), compression);
    const std::string command = std::string(QUICKSAND_BIN) + " view " + kTriaxialRun.string() + " --state " +
                                (dir / "view.json").string() + " --screenshot " + (dir / "s.png").string() + " > /dev/null";
    QCOMPARE(std::system(command.c_str()), 0);
    QVERIFY(fs::file_size(dir / "s.png") > 1000);
    std::ofstream(dir / "bad.json") << R"({"stage": "drained"})";
    try {
      quicksand::gui::read_view_state(dir / "bad.json");
      QFAIL("a state of stage 'drained' was read");
    } catch (const quicksand::gui::ViewStateError& e) {
      QVERIFY2(std::string(e.what()).find("key 'stage': expected \"shear\" or \"compression\"") != std::string::npos, e.what());
    }
    fs::remove_all(dir);
    MainWindow plain(kRun);
    QVERIFY(plain.stages().isEmpty());
  }

  // A run still writing: run.pvd lists two snapshots, then three; following the newest moves there.
  void liveRunGainsSnapshots() {
    const fs::path live = fs::temp_directory_path() / ("quicksand-viewer-live-" + std::to_string(QCoreApplication::applicationPid()));
    fs::remove_all(live);
    fs::copy(kRun, live, fs::copy_options::recursive);
    write_pvd_prefix(kRun / "run.pvd", live / "run.pvd", 2);
    const std::size_t rows = quicksand::render::read_series(kRun / "series.csv").rows();
    std::ofstream(live / "series.csv", std::ios::app) << "250,2.7e-05,0.0";  // a row being written
    MainWindow w(live);
    w.show();
    QCOMPARE(w.snapshot_count(), 2);
    QCOMPARE(w.series_chart().curves()[0].x.size(), rows);  // the unfinished row is not read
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

  // Playing through every snapshot of a 16-snapshot wet run eight times: the median of the live
  // anonymous memory after passes 6-8 within 10 MB of the median after passes 2-4, four passes
  // before. Measured here: a one-time step of about 6 MB after the third pass (the allocator and
  // the libraries settling; it stays), then flat within 0.5 MB; one snapshot kept a pass would add
  // 12 MB over the four passes, one kept per redraw 160 MB.
  void memoryStaysFlatOverEverySnapshot() {
    MainWindow w(kLongRun);
    w.show();
    QVERIFY2(w.snapshot_count() >= 10, qPrintable(w.status_text()));
    w.set_region(quicksand::gui::central_region(snapshot_of(kLongRun, 0), Region::Shape::box, 0.5));
    std::array<double, 8> after{};
    for (double& mb : after) {
      for (int i = 0; i < w.snapshot_count(); ++i) {
        w.set_snapshot(i);
        QCoreApplication::processEvents();
      }
      mb = resident_mb();
    }
    QString passes;
    for (double mb : after) passes += QString::number(mb, 'f', 1) + " ";
    qInfo("live memory after each pass (MB): %s", qPrintable(passes));
    QVERIFY2(w.status_text().isEmpty(), qPrintable(w.status_text()));
    const auto median3 = [&](int first) {
      std::array<double, 3> v{after[first], after[first + 1], after[first + 2]};
      std::sort(v.begin(), v.end());
      return v[1];
    };
    const double growth = median3(5) - median3(1);
    QVERIFY2(growth <= 10.0, qPrintable(QString("grew by %1 MB").arg(growth)));
  }

  // Save the state, reopen it: the same view; the headless screenshot of it equals the window's.
  void savedStateReopensTheView() {
    const fs::path dir = fs::temp_directory_path() / ("quicksand-viewer-state-" + std::to_string(QCoreApplication::applicationPid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const QString state = QString::fromStdString((dir / "view.json").string());
    const Region sphere = quicksand::gui::central_region(snapshot_of(kRun, 1), Region::Shape::sphere, 0.4);
    {
      MainWindow w(kRun);
      w.resize(900, 700);
      w.show();
      w.set_snapshot(1);
      w.set_field("coordination");
      w.set_colour_range(std::array{1.0, 9.0});
      w.set_region(sphere);
      w.set_picked(7);
      QVERIFY(w.save_state(state));
    }
    MainWindow again(kRun, quicksand::gui::read_view_state(state.toStdString()));
    again.resize(900, 700);
    again.show();
    QCOMPARE(again.snapshot_index(), 1);
    QCOMPARE(QString::fromStdString(again.state().field), QString("coordination"));
    QVERIFY(again.state().region == sphere);
    QVERIFY(again.state().colour_range == (std::array{1.0, 9.0}));
    QVERIFY(again.state().picked == 7);
    QVERIFY(again.grain_report().has_value() && again.grain_report()->id == 7);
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
