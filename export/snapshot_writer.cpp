#include "export/snapshot_writer.hpp"

#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "engine/io/atomic_file.hpp"
#include "export/datasets.hpp"

namespace quicksand::vtk_export {
namespace {

namespace fs = std::filesystem;

// zlib level 1: on the 14000-grain snapshot with pore water the files come out 1% larger than at
// the default level 5 (11.0 MB against 10.8 MB: Float64 data hardly compresses) for 0.33 s of CPU
// instead of 0.52 s (bench/snapshot_bench.cpp).
constexpr int kCompressionLevel = 1;

template <class Writer, class Data>
void write_xml(const fs::path& path, Data* data) {
  vtkNew<Writer> writer;
  writer->SetInputData(data);
  // Into memory, then to the file here: VTK 9.2's XML writers crash (a bad free in
  // DeletePositionArrays) when the disk fills in the middle of a piece.
  writer->WriteToOutputStringOn();
  // Inline binary (base64 in each DataArray), not appended: Debian 12's expat security updates
  // (libexpat1 2.5.0-1+deb12u5) defer reparsing, which breaks VTK 9.2's reading of an
  // AppendedData section (raw or base64; ParaView 5.11's reader included) once a file is larger
  // than a few kilobytes: such files written here could not be read back on an up-to-date machine.
  writer->SetDataModeToBinary();
  writer->SetCompressorTypeToZLib();
  writer->SetCompressionLevel(kCompressionLevel);
  writer->SetHeaderTypeToUInt64();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0)
    throw std::runtime_error(path.string() + ": cannot make the VTK file");
  const std::string text = writer->GetOutputString();
  write_atomically(path, [&](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

std::string step_name(std::int64_t step) {
  std::ostringstream s;
  s << "step_" << std::setw(10) << std::setfill('0') << step;
  return s.str();
}

std::string xml_header(const char* type) {
  return std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"") + type +
         "\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
}

}  // namespace

SnapshotWriter::SnapshotWriter(fs::path run_dir, bool append)
    : dir_(std::move(run_dir)), append_(append) {}

// Deferred to the first snapshot: the run has validated its directory by then (it never
// overwrites a run it was not asked to).
void SnapshotWriter::start() {
  started_ = true;
  const fs::path pvd = dir_ / "run.pvd";
  if (!append_) {
    fs::remove_all(dir_ / "snapshots");
    fs::remove(pvd);
  } else if (fs::exists(pvd)) {
    std::ifstream in(pvd);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in || text.find("<Collection>") == std::string::npos)
      throw std::runtime_error(pvd.string() + ": expected a ParaView collection (VTKFile type=\"Collection\") "
                               "to append the continued run's snapshots to");
    static const std::regex entry(R"re(<DataSet timestep="([^"]+)"[^>]*file="([^"]+)")re");
    for (std::sregex_iterator m(text.begin(), text.end(), entry), end; m != end; ++m)
      entries_.push_back({std::stod((*m)[1]), (*m)[2]});
  }
  fs::create_directories(dir_ / "snapshots");
}

void SnapshotWriter::write(const Simulation& s) {
  if (!started_) start();
  const std::string name = step_name(s.step);
  const fs::path pieces = dir_ / "snapshots" / name;
  fs::create_directories(pieces);
  std::vector<std::pair<std::string, std::string>> blocks;  // block name, file relative to the .vtm
  for (const SnapshotBlock& block : snapshot_blocks(s)) {
    auto* grid = vtkUnstructuredGrid::SafeDownCast(block.data);
    const std::string file = std::string(block.name) + (grid ? ".vtu" : ".vtp");
    blocks.emplace_back(block.name, name + "/" + file);
    if (grid) write_xml<vtkXMLUnstructuredGridWriter>(pieces / file, grid);
    else write_xml<vtkXMLPolyDataWriter>(pieces / file, vtkPolyData::SafeDownCast(block.data));
  }

  const std::string vtm = "snapshots/" + name + ".vtm";
  write_atomically(dir_ / vtm, [&](std::ostream& out) {
    out << xml_header("vtkMultiBlockDataSet") << "  <vtkMultiBlockDataSet>\n";
    for (std::size_t b = 0; b < blocks.size(); ++b)
      out << "    <DataSet index=\"" << b << "\" name=\"" << blocks[b].first << "\" file=\""
          << blocks[b].second << "\"/>\n";
    out << "  </vtkMultiBlockDataSet>\n</VTKFile>\n";
  });
  std::erase_if(entries_, [&](const Entry& e) { return e.time >= s.time || e.file == vtm; });
  entries_.push_back({s.time, vtm});
  write_collection();
}

bool SnapshotWriter::resume(double time, bool keep_at_time) {
  if (!started_) start();
  const auto dropped = [&](const Entry& e) { return e.time > time || (e.time == time && !keep_at_time); };
  for (const Entry& e : entries_) {
    if (!dropped(e)) continue;
    const fs::path vtm = dir_ / e.file;
    fs::remove_all(fs::path(vtm).replace_extension());  // its pieces
    fs::remove(vtm);
  }
  std::erase_if(entries_, dropped);
  write_collection();
  return std::any_of(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.time == time; });
}

void SnapshotWriter::write_collection() const {
  write_atomically(dir_ / "run.pvd", [&](std::ostream& out) {
    out << xml_header("Collection") << "  <Collection>\n" << std::setprecision(17);
    for (const Entry& e : entries_)
      out << "    <DataSet timestep=\"" << e.time << "\" group=\"\" part=\"0\" file=\"" << e.file
          << "\"/>\n";
    out << "  </Collection>\n</VTKFile>\n";
  });
}

}  // namespace quicksand::vtk_export
