// The VTK files of a run directory (docs/run_directory.md): written through the run's snapshot
// hook, read back with VTK's own readers, they hold the engine's state exactly (Float64
// everywhere, positions bit for bit), the contacts file gives back the Christoffersen stress, and
// run.pvd lists every snapshot with its time, a continued run appending to it.
#include <gtest/gtest.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "engine/core/contact_records.hpp"
#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"
#include "engine_test_support.hpp"
#include "export/snapshot_writer.hpp"
#include "render/run_reader.hpp"

namespace quicksand {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("quicksand-export-" + name);
  fs::remove_all(p);
  return p;
}

std::string scene_text(int steps, int interval, bool pore_water) {
  return std::string("[grains]\nfile = \"") + QUICKSAND_TEST_DATA + "/packing5k_2000.txt\"\n" +
         "[walls]\nall = { control = \"servo\", stress = 8.0e3 }\n[run]\nsteps = " +
         std::to_string(steps) + "\n[output]\nsnapshot_interval = " + std::to_string(interval) +
         "\n" + (pore_water ? "[pore_water]\ncells_per_part = 33\n" : "");
}

// What the hook saw of the last state it was given.
struct Expected {
  std::vector<Vec3> position;
  Eigen::Matrix3d stress;
  std::size_t contacts = 0, cells = 0;
  double time = 0.0;
  std::array<double, 6> wall_stress{};
};

RunResult run(const std::string& text, const fs::path& out, bool append, Expected* last = nullptr,
              std::optional<fs::path> restart = {}) {
  const test::SingleThread serial;
  vtk_export::SnapshotWriter writer(out, append);
  RunOptions o;
  o.out_dir = out;
  o.restart = restart;
  o.outputs.snapshot = [&](const Simulation& s, const SnapshotPiece&) {
    writer.write(s);
    if (!last) return;
    last->position = s.grains.position;
    last->stress = contact_stress(s);
    last->contacts = contact_records(s).size();
    last->cells = pore_records(s).size();
    last->time = s.time;
    for (int w = 0; w < 6; ++w) last->wall_stress[w] = s.box.stress(w);
  };
  std::ostringstream log;
  return run_scene(parse_scene(text, out.string() + ".toml"), o, log);
}

std::string text_of(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::pair<double, std::string>> collection(const fs::path& dir) {
  const std::string text = text_of(dir / "run.pvd");
  static const std::regex entry(R"re(timestep="([^"]+)"[^>]*file="([^"]+)")re");
  std::vector<std::pair<double, std::string>> out;
  for (std::sregex_iterator m(text.begin(), text.end(), entry), end; m != end; ++m)
    out.emplace_back(std::stod((*m)[1]), (*m)[2]);
  return out;
}

Simulation one_grain() {
  Simulation s;
  s.material = test::paper_material(0.2, 0.2);
  s.grains.add(0, {0.005, 0.005, 0.005}, 1e-3, 3000.0);
  s.box = Box::around({0, 0, 0}, {0.01, 0.01, 0.01});
  s.skin = 1e-5;
  s.prepare(false);
  return s;
}

template <class Reader>
auto read(const fs::path& file) {
  vtkNew<Reader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  return vtkSmartPointer<std::remove_pointer_t<decltype(reader->GetOutput())>>(reader->GetOutput());
}

void expect_float64(vtkFieldData* data, const char* name, int components) {
  vtkDataArray* a = data->GetArray(name);
  ASSERT_NE(a, nullptr) << name;
  EXPECT_EQ(a->GetDataType(), VTK_DOUBLE) << name;
  EXPECT_EQ(a->GetNumberOfComponents(), components) << name;
}

TEST(SnapshotFiles, HoldTheStateAndItsStress) {
  const fs::path out = scratch("state");
  Expected last;
  ASSERT_EQ(run(scene_text(100, 50, true), out, false, &last).outcome, RunOutcome::completed);
  const auto entries = collection(out);
  ASSERT_EQ(entries.size(), 3u);  // steps 0, 50, 100
  EXPECT_EQ(entries.back().first, last.time);  // 17 digits: the same double
  EXPECT_EQ(entries.back().second, "snapshots/step_0000000100.vtm");
  const fs::path pieces = out / "snapshots" / "step_0000000100";
  const std::string vtm = text_of(out / entries.back().second);
  for (const char* block : {"grains", "contacts", "pores", "walls"})
    EXPECT_NE(vtm.find(std::string("name=\"") + block + "\""), std::string::npos) << block;

  const auto grains = read<vtkXMLPolyDataReader>(pieces / "grains.vtp");
  ASSERT_EQ(grains->GetNumberOfPoints(), static_cast<vtkIdType>(last.position.size()));
  EXPECT_EQ(grains->GetPoints()->GetDataType(), VTK_DOUBLE);
  for (std::size_t i = 0; i < last.position.size(); ++i) {
    const double* x = grains->GetPoint(static_cast<vtkIdType>(i));
    ASSERT_EQ((Vec3{x[0], x[1], x[2]}), last.position[i]) << "grain " << i;  // bit for bit
  }
  for (const auto& [name, components] : {std::pair{"radius", 1}, {"velocity", 3},
                                         {"angular_velocity", 3}, {"force", 3}, {"torque", 3}})
    expect_float64(grains->GetPointData(), name, components);
  for (const char* name : {"id", "coordination", "wall_contacts"})
    EXPECT_NE(grains->GetPointData()->GetArray(name), nullptr) << name;
  expect_float64(grains->GetFieldData(), "TimeValue", 1);
  expect_float64(grains->GetFieldData(), "box_size", 3);
  expect_float64(grains->GetFieldData(), "reference_box_size", 3);
  EXPECT_EQ(grains->GetFieldData()->GetArray("TimeValue")->GetTuple1(0), last.time);
  EXPECT_EQ(grains->GetFieldData()->GetArray("step")->GetTuple1(0), 100.0);

  // sum f (x) b / V from the file alone equals the engine's contact stress (1e-12 relative).
  const auto contacts = read<vtkXMLPolyDataReader>(pieces / "contacts.vtp");
  ASSERT_EQ(contacts->GetNumberOfCells(), static_cast<vtkIdType>(last.contacts));
  for (const char* name : {"contact_point", "branch", "normal_force", "tangential_force", "force",
                           "viscous_force"})
    expect_float64(contacts->GetCellData(), name, 3);
  expect_float64(contacts->GetCellData(), "overlap", 1);
  for (const char* name : {"sliding", "wall", "id_i", "id_j"})
    EXPECT_NE(contacts->GetCellData()->GetArray(name), nullptr) << name;
  vtkDataArray* force = contacts->GetCellData()->GetArray("force");
  vtkDataArray* branch = contacts->GetCellData()->GetArray("branch");
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (vtkIdType k = 0; k < contacts->GetNumberOfCells(); ++k) {
    const double* f = force->GetTuple3(k);
    const double f_k[3] = {f[0], f[1], f[2]};
    const double* b = branch->GetTuple3(k);
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c) sum(a, c) += f_k[a] * b[c];
  }
  const double* size = contacts->GetFieldData()->GetArray("box_size")->GetTuple3(0);
  const Eigen::Matrix3d from_file = 0.5 * (sum + sum.transpose()) / (size[0] * size[1] * size[2]);
  EXPECT_LE((from_file - last.stress).norm(), 1e-12 * last.stress.norm());

  const auto pores = read<vtkXMLUnstructuredGridReader>(pieces / "pores.vtu");
  EXPECT_EQ(pores->GetNumberOfCells(), static_cast<vtkIdType>(last.cells));
  EXPECT_EQ(pores->GetCellType(0), VTK_TETRA);
  for (const char* name : {"pore_pressure", "volumetric_strain", "volume", "reference_volume"})
    expect_float64(pores->GetCellData(), name, 1);
  for (const char* name : {"partition", "inverted"})
    EXPECT_NE(pores->GetCellData()->GetArray(name), nullptr) << name;

  const auto walls = read<vtkXMLPolyDataReader>(pieces / "walls.vtp");
  ASSERT_EQ(walls->GetNumberOfCells(), 6);
  expect_float64(walls->GetCellData(), "force", 3);
  for (int w = 0; w < 6; ++w)
    EXPECT_EQ(walls->GetCellData()->GetArray("stress")->GetTuple1(w), last.wall_stress[w]);

  // Inline binary (appended data cannot be read back with Debian's current expat), zlib,
  // 64-bit headers; no temporary file left behind.
  const std::string head = text_of(pieces / "grains.vtp").substr(0, 4000);
  EXPECT_NE(head.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_NE(head.find("header_type=\"UInt64\""), std::string::npos);
  EXPECT_NE(head.find("format=\"binary\""), std::string::npos);
  EXPECT_EQ(head.find("AppendedData"), std::string::npos);
  for (const auto& f : fs::recursive_directory_iterator(out))
    EXPECT_EQ(f.path().string().find(".partial"), std::string::npos) << f.path();
}

TEST(SnapshotFiles, DryRunHasNoPoresBlock) {
  const fs::path out = scratch("dry");
  ASSERT_EQ(run(scene_text(20, 0, false), out, false).outcome, RunOutcome::completed);
  const auto entries = collection(out);
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(text_of(out / entries[0].second).find("pores"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "snapshots" / "step_0000000020" / "pores.vtu"));
}

TEST(SnapshotFiles, ContinuedRunAppendsToRunPvd) {
  const fs::path out = scratch("append");
  ASSERT_EQ(run(scene_text(100, 50, false), out, false).outcome, RunOutcome::completed);
  ASSERT_EQ(run(scene_text(200, 50, false), out, true, nullptr, out / "checkpoint.h5").outcome,
            RunOutcome::completed);
  const auto entries = collection(out);
  ASSERT_EQ(entries.size(), 5u);  // 0, 50, 100, then 150, 200
  EXPECT_EQ(entries.back().second, "snapshots/step_0000000200.vtm");
  for (std::size_t k = 1; k < entries.size(); ++k) EXPECT_GT(entries[k].first, entries[k - 1].first);
  // A new run over it (not appending: --overwrite) starts run.pvd and snapshots/ afresh.
  Simulation s = one_grain();
  s.step = 7;
  vtk_export::SnapshotWriter(out, false).write(s);
  ASSERT_EQ(collection(out).size(), 1u);
  std::size_t files = 0;
  for (const auto& f : fs::directory_iterator(out / "snapshots")) files += f.is_regular_file();
  EXPECT_EQ(files, 1u);
}

// One rank of a distributed run as the snapshot writer sees it, with no other rank to wait for: its
// collectives return its own answer (no piece fails here).
class LoneRank final : public Comm {
 public:
  LoneRank(int rank, int size) : rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  bool any(bool mine) const override { return mine; }
  double max(double mine) const override { return mine; }
  std::int64_t sum(std::int64_t mine) const override { return mine; }
  std::vector<std::byte> all_gather(std::span<const std::byte>) const override { throw std::logic_error("unused"); }
  [[noreturn]] void abort(int) const override { std::abort(); }
  std::vector<std::vector<std::byte>> exchange(const std::vector<std::vector<std::byte>>&,
                                               std::span<const std::size_t>) const override {
    throw std::logic_error("unused");
  }

 private:
  int rank_, size_;
};

// The wet 2000-grain packing's snapshot written whole, and in three pieces as three ranks write
// them (grains [0, 512), [512, 1536), [1536, 2000)): read back by render::read_snapshot, the pieces
// give the whole snapshot's grains, contacts (as a set), pores (joined onto the grains' points: a
// point a grain) and walls, value for value.
TEST(SnapshotFiles, ARanksPiecesReadBackAsTheWholeSnapshot) {
  const fs::path whole = scratch("whole"), pieces = scratch("pieces");
  const test::SingleThread serial;
  RunOptions o;
  o.out_dir = scratch("pieces-run");
  o.outputs.snapshot = [&](const Simulation& s, const SnapshotPiece&) {
    vtk_export::SnapshotWriter(whole, false).write(s);
    vtk_export::SnapshotWriter writer(pieces, false);
    const std::size_t cuts[] = {0, 512, 1536, s.grains.size()};
    for (int r : {0, 1, 2}) {  // the first rank makes the directory the others' pieces land in
      const LoneRank rank(r, 3);
      writer.write(s, {&rank, {cuts[r], cuts[r + 1]}});
    }
  };
  std::ostringstream log;
  const RunResult result = run_scene(parse_scene(scene_text(20, 0, true), "pieces.toml"), o, log);
  ASSERT_EQ(result.outcome, RunOutcome::completed) << result.message << "\n" << log.str();
  const auto vtm = [](const fs::path& dir) { return render::read_run_collection(dir).back().vtm; };
  const render::SnapshotData a = render::read_snapshot(vtm(whole)), b = render::read_snapshot(vtm(pieces));
  EXPECT_EQ(b.grains_file.filename(), "grains_0.vtp");
  for (int r = 0; r < 3; ++r)
    for (const char* block : {"grains_%d.vtp", "contacts_%d.vtp", "pores_%d.vtu"}) {
      char name[32];
      std::snprintf(name, sizeof name, block, r);
      EXPECT_TRUE(fs::exists(b.grains_file.parent_path() / name)) << name;
    }
  const auto values = [](vtkDataArray* array) {
    std::vector<double> v(static_cast<std::size_t>(array->GetNumberOfValues()));
    for (vtkIdType k = 0; k < array->GetNumberOfValues(); ++k) v[k] = array->GetVariantValue(k).ToDouble();
    return v;
  };
  const auto same = [&](vtkFieldData* want, vtkFieldData* got, const std::string& what) {
    ASSERT_EQ(got->GetNumberOfArrays(), want->GetNumberOfArrays()) << what;
    for (int k = 0; k < want->GetNumberOfArrays(); ++k) {
      vtkDataArray* w = want->GetArray(k);
      ASSERT_TRUE(got->GetArray(w->GetName())) << what << ": no " << w->GetName();
      EXPECT_EQ(values(got->GetArray(w->GetName())), values(w)) << what << ": " << w->GetName();
    }
  };
  ASSERT_EQ(b.grains->GetNumberOfPoints(), a.grains->GetNumberOfPoints());
  EXPECT_EQ(values(b.grains->GetPoints()->GetData()), values(a.grains->GetPoints()->GetData()));
  same(a.grains->GetPointData(), b.grains->GetPointData(), "grains");
  same(a.grains->GetFieldData(), b.grains->GetFieldData(), "grains' field data");
  same(a.walls->GetCellData(), b.walls->GetCellData(), "walls");
  ASSERT_TRUE(a.pores && b.pores);
  EXPECT_EQ(b.pores->GetNumberOfPoints(), a.pores->GetNumberOfPoints());  // joined: a point a grain
  EXPECT_EQ(values(b.pores->GetCells()->GetConnectivityArray()), values(a.pores->GetCells()->GetConnectivityArray()));
  same(a.pores->GetCellData(), b.pores->GetCellData(), "pores");
  same(a.pores->GetFieldData(), b.pores->GetFieldData(), "pores' field data");
  // The contacts: each rank's own grains' in turn, so compared as a set of rows.
  const auto rows = [&](vtkPolyData* contacts) {
    vtkCellData* cd = contacts->GetCellData();
    std::vector<std::vector<double>> out(static_cast<std::size_t>(contacts->GetNumberOfCells()));
    std::vector<std::string> names;
    for (int k = 0; k < cd->GetNumberOfArrays(); ++k) names.push_back(cd->GetArrayName(k));
    std::sort(names.begin(), names.end());  // rows sorted whole: the same order on both sides
    for (vtkIdType c = 0; c < contacts->GetNumberOfCells(); ++c)
      for (const std::string& name : names)
        for (int j = 0; j < cd->GetArray(name.c_str())->GetNumberOfComponents(); ++j)
          out[c].push_back(cd->GetArray(name.c_str())->GetComponent(c, j));
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_EQ(rows(b.contacts), rows(a.contacts));
  EXPECT_GT(a.contacts->GetNumberOfCells(), 4000);
}

TEST(SnapshotFiles, CorruptRunPvdIsNamed) {
  const fs::path out = scratch("corrupt");
  fs::create_directories(out);
  std::ofstream(out / "run.pvd") << "not a collection";
  vtk_export::SnapshotWriter writer(out, true);
  const Simulation s = one_grain();
  try {
    writer.write(s);
    FAIL() << "a corrupt run.pvd was appended to";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((out / "run.pvd").string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace quicksand
