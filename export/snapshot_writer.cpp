#include "export/snapshot_writer.hpp"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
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

// Writes one block's dataset as `base`.vtu or .vtp in `dir`; returns the file's name.
std::string write_dataset(const fs::path& dir, const std::string& base, vtkDataSet* data) {
  if (auto* grid = vtkUnstructuredGrid::SafeDownCast(data)) {
    write_xml<vtkXMLUnstructuredGridWriter>(dir / (base + ".vtu"), grid);
    return base + ".vtu";
  }
  write_xml<vtkXMLPolyDataWriter>(dir / (base + ".vtp"), vtkPolyData::SafeDownCast(data));
  return base + ".vtp";
}

// A rank's piece of a block: grains_2.vtp, pores_0.vtu.
std::string piece_file(const std::string& block, int rank, bool grid) {
  return block + "_" + std::to_string(rank) + (grid ? ".vtu" : ".vtp");
}

// The XML type of the arrays the datasets hold.
const char* xml_type(vtkDataArray* a) {
  switch (a->GetDataType()) {
    case VTK_DOUBLE: return "Float64";
    case VTK_INT: return "Int32";
    case VTK_UNSIGNED_CHAR: return "UInt8";
    case VTK_LONG:
    case VTK_LONG_LONG: return "Int64";
    default: throw std::logic_error(std::string("snapshot: no XML type for the array ") + a->GetName());
  }
}

void declare_arrays(std::ostream& out, const char* element, vtkFieldData* arrays) {
  out << "    <" << element << ">\n";
  for (int k = 0; k < arrays->GetNumberOfArrays(); ++k) {
    vtkDataArray* a = arrays->GetArray(k);
    out << "      <PDataArray type=\"" << xml_type(a) << "\" Name=\"" << a->GetName()
        << "\" NumberOfComponents=\"" << a->GetNumberOfComponents() << "\"/>\n";
  }
  out << "    </" << element << ">\n";
}

// The summary of a block written in pieces (.pvtp / .pvtu): the arrays as `data` (the first
// rank's piece) holds them, then every rank's piece file. The field data (time, step, box) is in
// every piece; the readers take it from the first.
std::string piece_summary(const SnapshotBlock& block, int ranks) {
  const bool grid = vtkUnstructuredGrid::SafeDownCast(block.data) != nullptr;
  const char* type = grid ? "PUnstructuredGrid" : "PPolyData";
  std::ostringstream out;
  out << xml_header(type) << "  <" << type << " GhostLevel=\"0\">\n";
  declare_arrays(out, "PPointData", block.data->GetPointData());
  declare_arrays(out, "PCellData", block.data->GetCellData());
  out << "    <PPoints>\n      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n    </PPoints>\n";
  for (int r = 0; r < ranks; ++r) out << "    <Piece Source=\"" << piece_file(block.name, r, grid) << "\"/>\n";
  out << "  </" << type << ">\n</VTKFile>\n";
  return out.str();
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

void SnapshotWriter::write(const Simulation& s, const SnapshotPiece& piece) {
  const bool first = !piece.ranks || piece.ranks->rank() == 0;
  const std::string name = step_name(s.step);
  const fs::path pieces = dir_ / "snapshots" / name;
  // The first rank clears an overwritten run's snapshots and makes the directory before any
  // rank's piece lands in it.
  on_every_rank(piece.ranks, [&] {
    if (!first) return;
    if (!started_) start();
    fs::create_directories(pieces);
  });
  started_ = true;
  std::vector<BlockFiles> blocks;
  if (piece.ranks) {
    blocks = write_pieces(s, piece, pieces);
  } else {
    for (const SnapshotBlock& block : snapshot_blocks(s))
      blocks.push_back({block.name, {write_dataset(pieces, block.name, block.data)}});
  }
  if (!first) return;

  // A block in pieces is a multipiece (VTK's <Piece>, which ParaView reads and shares among its
  // own ranks); VTK's .vtm reader takes no .pvtp.
  const std::string vtm = "snapshots/" + name + ".vtm";
  write_atomically(dir_ / vtm, [&](std::ostream& out) {
    out << xml_header("vtkMultiBlockDataSet") << "  <vtkMultiBlockDataSet>\n";
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      const BlockFiles& block = blocks[b];
      if (block.files.size() == 1) {
        out << "    <DataSet index=\"" << b << "\" name=\"" << block.name << "\" file=\"" << name << "/"
            << block.files[0] << "\"/>\n";
        continue;
      }
      out << "    <Piece index=\"" << b << "\" name=\"" << block.name << "\">\n";
      for (std::size_t r = 0; r < block.files.size(); ++r)
        out << "      <DataSet index=\"" << r << "\" file=\"" << name << "/" << block.files[r] << "\"/>\n";
      out << "    </Piece>\n";
    }
    out << "  </vtkMultiBlockDataSet>\n</VTKFile>\n";
  });
  std::erase_if(entries_, [&](const Entry& e) { return e.time >= s.time || e.file == vtm; });
  entries_.push_back({s.time, vtm});
  write_collection();
}

// Every rank its pieces (grains_<rank>.vtp, ...), a collective; the first rank then a summary of
// each block's pieces (.pvtp / .pvtu: one dataset to open in ParaView) and the walls, whole. The
// blocks for the .vtm, on the first rank.
std::vector<SnapshotWriter::BlockFiles> SnapshotWriter::write_pieces(const Simulation& s, const SnapshotPiece& piece,
                                                                     const fs::path& pieces) const {
  const int rank = piece.ranks->rank();
  std::vector<SnapshotBlock> mine;
  on_every_rank(piece.ranks, [&] {
    mine = piece_blocks(s, piece.grains);
    for (const SnapshotBlock& block : mine) {
      const bool grid = vtkUnstructuredGrid::SafeDownCast(block.data) != nullptr;
      write_dataset(pieces, fs::path(piece_file(block.name, rank, grid)).stem().string(), block.data);
    }
  });
  std::vector<BlockFiles> blocks;
  if (rank != 0) return blocks;
  for (const SnapshotBlock& block : mine) {
    const bool grid = vtkUnstructuredGrid::SafeDownCast(block.data) != nullptr;
    const std::string summary = piece_summary(block, piece.ranks->size());
    write_atomically(pieces / (block.name + std::string(grid ? ".pvtu" : ".pvtp")), [&](std::ostream& out) { out << summary; });
    BlockFiles files{block.name, {}};
    for (int r = 0; r < piece.ranks->size(); ++r) files.files.push_back(piece_file(block.name, r, grid));
    blocks.push_back(std::move(files));
  }
  blocks.push_back({"walls", {write_dataset(pieces, "walls", walls_dataset(s))}});
  return blocks;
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
