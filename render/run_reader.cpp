#include "render/run_reader.hpp"

#include <vtkCallbackCommand.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <fstream>
#include <regex>
#include <sstream>

namespace quicksand::render {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& file, const std::string& what) {
  std::ifstream in(file);
  if (!in) throw RunReadError(file.string() + ": cannot read it: expected " + what);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// VTK reports a bad file through its error event (and would only print it): collected here.
struct ErrorLog {
  std::string text;
  static void collect(vtkObject*, unsigned long, void* self, void* message) {
    static_cast<ErrorLog*>(self)->text += static_cast<const char*>(message);
  }
};

template <class Reader>
auto read_piece(const fs::path& file, const char* what) {
  if (!fs::exists(file)) throw RunReadError(file.string() + ": missing: expected the " + what);
  vtkNew<Reader> reader;
  ErrorLog log;
  vtkNew<vtkCallbackCommand> on_error;
  on_error->SetCallback(&ErrorLog::collect);
  on_error->SetClientData(&log);
  reader->AddObserver(vtkCommand::ErrorEvent, on_error);
  reader->SetFileName(file.c_str());
  reader->Update();
  auto* out = reader->GetOutput();
  if (!log.text.empty() || reader->GetErrorCode() != 0 || !out)
    throw RunReadError(file.string() + ": not a readable VTK XML file: expected the " + what +
                       (log.text.empty() ? "" : " (" + log.text + ")"));
  return vtkSmartPointer<std::remove_pointer_t<decltype(out)>>(out);
}

const double* field_tuple(vtkDataObject* data, const char* name, int components,
                          const fs::path& file) {
  vtkDataArray* a = data->GetFieldData()->GetArray(name);
  if (!a || a->GetNumberOfComponents() != components || a->GetNumberOfTuples() < 1)
    throw RunReadError(file.string() + ": missing field data array '" + name + "' (" +
                       std::to_string(components) + " component(s))");
  return a->GetTuple(0);
}

}  // namespace

std::vector<SnapshotEntry> read_run_collection(const fs::path& run_dir) {
  if (!fs::is_directory(run_dir))
    throw RunReadError(run_dir.string() + ": not a directory: expected a run directory written by "
                       "`quicksand run`");
  const fs::path pvd = run_dir / "run.pvd";
  const std::string text = slurp(pvd, "the run's list of snapshots (written by `quicksand run`)");
  if (text.find("<Collection>") == std::string::npos)
    throw RunReadError(pvd.string() + ": expected a ParaView collection (VTKFile type=\"Collection\")");
  std::vector<SnapshotEntry> out;
  static const std::regex entry(R"re(<DataSet timestep="([^"]+)"[^>]*file="([^"]+)")re");
  for (std::sregex_iterator m(text.begin(), text.end(), entry), end; m != end; ++m)
    out.push_back({std::stod((*m)[1]), fs::absolute(run_dir / std::string((*m)[2]))});
  if (out.empty()) throw RunReadError(pvd.string() + ": lists no snapshot (no <DataSet> entries)");
  return out;
}

SnapshotData read_snapshot(const fs::path& vtm) {
  const std::string text = slurp(vtm, "a snapshot (.vtm multiblock)");
  SnapshotData s;
  s.vtm = vtm;
  static const std::regex block(R"re(<DataSet index="\d+" name="(\w+)" file="([^"]+)")re");
  for (std::sregex_iterator m(text.begin(), text.end(), block), end; m != end; ++m) {
    const std::string name = (*m)[1];
    const fs::path file = vtm.parent_path() / std::string((*m)[2]);
    if (name == "grains") {
      s.grains = read_piece<vtkXMLPolyDataReader>(file, "grains (.vtp)");
      s.grains_file = file;
    } else if (name == "contacts") {
      s.contacts = read_piece<vtkXMLPolyDataReader>(file, "contacts (.vtp)");
      s.contacts_file = file;
    } else if (name == "walls") {
      s.walls = read_piece<vtkXMLPolyDataReader>(file, "walls (.vtp)");
      s.walls_file = file;
    } else if (name == "pores") {
      s.pores = read_piece<vtkXMLUnstructuredGridReader>(file, "pores (.vtu)");
      s.pores_file = file;
    }
  }
  for (const auto& [data, name] : {std::pair{s.grains.Get(), "grains"}, {s.contacts.Get(), "contacts"},
                                   {s.walls.Get(), "walls"}})
    if (!data)
      throw RunReadError(vtm.string() + ": no '" + name + "' block: expected the blocks grains, "
                         "contacts, walls (and pores with pore water)");
  s.time = field_tuple(s.grains, "TimeValue", 1, s.grains_file)[0];
  s.step = static_cast<long long>(field_tuple(s.grains, "step", 1, s.grains_file)[0]);
  const double lz = field_tuple(s.grains, "box_size", 3, s.grains_file)[2];
  const double lz0 = field_tuple(s.grains, "reference_box_size", 3, s.grains_file)[2];
  s.axial_strain = 1.0 - lz / lz0;
  return s;
}

void require_point_array(vtkPolyData* data, const char* name, const fs::path& file) {
  if (!data->GetPointData()->GetArray(name))
    throw RunReadError(file.string() + ": missing point array '" + name + "'");
}

void require_cell_array(vtkDataSet* data, const char* name, const fs::path& file) {
  if (!data->GetCellData()->GetArray(name))
    throw RunReadError(file.string() + ": missing cell array '" + name + "'");
}

}  // namespace quicksand::render
