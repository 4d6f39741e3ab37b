#include "render/run_reader.hpp"

#include <vtkAppendFilter.h>
#include <vtkAppendPolyData.h>
#include <vtkCallbackCommand.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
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
#include <unordered_map>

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

// A block's files in order appended into one dataset: a distributed run's pieces, a rank's each.
template <class Reader>
auto read_pieces(const std::vector<fs::path>& files, const char* what) {
  auto first = read_piece<Reader>(files.front(), what);
  if (files.size() == 1) return first;
  using Data = std::remove_pointer_t<decltype(first.Get())>;
  std::conditional_t<std::is_same_v<Data, vtkPolyData>, vtkNew<vtkAppendPolyData>, vtkNew<vtkAppendFilter>> append;
  append->AddInputData(first);
  for (std::size_t k = 1; k < files.size(); ++k) append->AddInputData(read_piece<Reader>(files[k], what));
  append->Update();
  vtkSmartPointer<Data> joined = append->GetOutput();
  joined->GetFieldData()->ShallowCopy(first->GetFieldData());  // the time, step and box: every piece's
  return joined;
}

// The blocks a .vtm lists, by name, each with its file or, for a distributed run's block (a
// <Piece> of datasets), its pieces' files in order.
std::vector<std::pair<std::string, std::vector<fs::path>>> listed_blocks(const std::string& text, const fs::path& dir) {
  static const std::regex entry(
      R"re(<DataSet index="\d+" name="(\w+)" file="([^"]+)"|<Piece index="\d+" name="(\w+)">([\s\S]*?)</Piece>)re");
  static const std::regex piece(R"re(<DataSet index="\d+" file="([^"]+)")re");
  std::vector<std::pair<std::string, std::vector<fs::path>>> blocks;
  for (std::sregex_iterator m(text.begin(), text.end(), entry), end; m != end; ++m) {
    if ((*m)[1].matched) {
      blocks.push_back({(*m)[1], {dir / std::string((*m)[2])}});
      continue;
    }
    const std::string inner = (*m)[4];
    std::vector<fs::path> files;
    for (std::sregex_iterator p(inner.begin(), inner.end(), piece); p != end; ++p) files.push_back(dir / std::string((*p)[1]));
    if (!files.empty()) blocks.push_back({(*m)[3], files});
  }
  return blocks;
}

const double* field_tuple(vtkDataObject* data, const char* name, int components,
                          const fs::path& file) {
  vtkDataArray* a = data->GetFieldData()->GetArray(name);
  if (!a || a->GetNumberOfComponents() != components || a->GetNumberOfTuples() < 1)
    throw RunReadError(file.string() + ": missing field data array '" + name + "' (" +
                       std::to_string(components) + " component(s))");
  return a->GetTuple(0);
}

// A distributed run's pores come in pieces whose points are their cells' corners, each with its
// grain's `id`: joined onto the grains' points, as one process writes them (a point a grain).
vtkSmartPointer<vtkUnstructuredGrid> joined_pores(vtkUnstructuredGrid* pieces, const fs::path& pores_file,
                                                  vtkPolyData* grains, const fs::path& grains_file) {
  vtkDataArray* corner_id = pieces->GetPointData()->GetArray("id");
  vtkDataArray* grain_id = grains->GetPointData()->GetArray("id");
  if (!grain_id) throw RunReadError(grains_file.string() + ": missing point array 'id' (the pores' pieces refer to it)");
  std::unordered_map<long long, vtkIdType> point_of;
  for (vtkIdType i = 0; i < grains->GetNumberOfPoints(); ++i) point_of.emplace(static_cast<long long>(grain_id->GetTuple1(i)), i);
  auto joined = vtkSmartPointer<vtkUnstructuredGrid>::New();
  joined->SetPoints(grains->GetPoints());
  joined->AllocateExact(pieces->GetNumberOfCells(), 4);
  vtkNew<vtkIdList> corners;
  for (vtkIdType c = 0; c < pieces->GetNumberOfCells(); ++c) {
    pieces->GetCellPoints(c, corners);
    for (vtkIdType k = 0; k < corners->GetNumberOfIds(); ++k) {
      const auto id = static_cast<long long>(corner_id->GetTuple1(corners->GetId(k)));
      const auto at = point_of.find(id);
      if (at == point_of.end())
        throw RunReadError(pores_file.string() + ": cell " + std::to_string(c) + " has a corner of grain id " +
                           std::to_string(id) + ", which " + grains_file.string() + " does not hold");
      corners->SetId(k, at->second);
    }
    joined->InsertNextCell(pieces->GetCellType(c), corners);
  }
  joined->GetCellData()->ShallowCopy(pieces->GetCellData());
  joined->GetFieldData()->ShallowCopy(pieces->GetFieldData());
  return joined;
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
  std::vector<std::function<void()>> reads;
  std::set<std::string> named;  // a block listed twice is read once
  for (const auto& [name, files] : listed_blocks(text, vtm.parent_path())) {
    if (!named.insert(name).second) continue;
    const auto read_into = [&reads, &files](auto& data, fs::path& data_file, auto reader_tag, const char* what) {
      using Reader = typename decltype(reader_tag)::type;
      data_file = files.front();
      reads.emplace_back([&data, files, what] { data = read_pieces<Reader>(files, what); });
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
  if (s.pores && s.pores->GetPointData()->GetArray("id")) s.pores = joined_pores(s.pores, s.pores_file, s.grains, s.grains_file);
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
