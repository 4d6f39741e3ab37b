#include "render/run_reader.hpp"

#include <vtkCallbackCommand.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSMPTools.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <fstream>
#include <exception>
#include <functional>
#include <regex>
#include <set>
#include <sstream>
#include <type_traits>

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

// The blocks are read side by side on VTK's thread pool (contacts and pores hold most of a
// snapshot's bytes; a pool, not a thread per read, keeps the allocator's arenas few); a block that
// cannot be read is reported in the order the .vtm lists them.
SnapshotData read_snapshot(const fs::path& vtm) {
  const std::string text = slurp(vtm, "a snapshot (.vtm multiblock)");
  SnapshotData s;
  s.vtm = vtm;
  static const std::regex block(R"re(<DataSet index="\d+" name="(\w+)" file="([^"]+)")re");
  std::vector<std::function<void()>> reads;
  std::set<std::string> named;  // a block listed twice is read once
  for (std::sregex_iterator m(text.begin(), text.end(), block), end; m != end; ++m) {
    const std::string name = (*m)[1];
    if (!named.insert(name).second) continue;
    const fs::path file = vtm.parent_path() / std::string((*m)[2]);
    const auto read_into = [&reads, file](auto& data, fs::path& data_file, auto reader_tag, const char* what) {
      using Reader = typename decltype(reader_tag)::type;
      data_file = file;
      reads.emplace_back([&data, file, what] { data = read_piece<Reader>(file, what); });
    };
    if (name == "grains") read_into(s.grains, s.grains_file, std::type_identity<vtkXMLPolyDataReader>{}, "grains (.vtp)");
    else if (name == "contacts") read_into(s.contacts, s.contacts_file, std::type_identity<vtkXMLPolyDataReader>{}, "contacts (.vtp)");
    else if (name == "walls") read_into(s.walls, s.walls_file, std::type_identity<vtkXMLPolyDataReader>{}, "walls (.vtp)");
    else if (name == "pores") read_into(s.pores, s.pores_file, std::type_identity<vtkXMLUnstructuredGridReader>{}, "pores (.vtu)");
  }
  std::vector<std::exception_ptr> errors(reads.size());
  vtkSMPTools::For(0, static_cast<vtkIdType>(reads.size()), 1, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType k = begin; k < end; ++k) try {
        reads[k]();
      } catch (...) {
        errors[k] = std::current_exception();
      }
  });
  for (const std::exception_ptr& error : errors)
    if (error) std::rethrow_exception(error);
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
