#include "engine/series.hpp"

#include <hdf5.h>

#include <sstream>
#include <stdexcept>

#include "engine/hdf5_file.hpp"
#include "engine/measure.hpp"
#include "engine/pore_stage.hpp"

namespace quicksand {
namespace {

struct SeriesError : std::runtime_error {
  using std::runtime_error::runtime_error;
  static constexpr const char* kHint = "";
};

}  // namespace

std::string series_header() {
  std::string h;
  for (const SeriesColumn& c : kSeriesColumns) {
    if (!h.empty()) h += ',';
    h += c.name;
  }
  return h;
}

SeriesRow measure_row(const Simulation& s) {
  const Energies e = energies(s);
  const StressInvariants total = invariants(wall_stress(s.box));
  const StressInvariants effective = invariants(contact_stress(s, true));
  const PoreMeasures pore = pore_measures(s);
  const Coordination cn = coordination(s);
  const Box& b = s.box;
  return {static_cast<double>(s.step), s.time, axial_strain(b),
          1.0 - b.volume() / b.reference_volume(), pore.eps_v_cells, total.p, total.q,
          effective.p, effective.q, pore.u_b, cn.cn, cn.cn_mech,
          static_cast<double>(pore.inverted_cells), e.kinetic, e.contact + e.wall, pore.energy,
          s.last_report().contacts.max_overlap_ratio, b.stress(0), b.stress(1), b.stress(2),
          b.stress(3), b.stress(4), b.stress(5), b.length(0), b.length(1), b.length(2)};
}

std::vector<SeriesRow> read_series_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot read the time series");
  std::string line;
  std::getline(in, line);
  if (line != series_header())
    throw std::runtime_error(path.string() + ":1: expected the header '" + series_header() + "'");
  std::vector<SeriesRow> rows;
  for (int number = 2; std::getline(in, line); ++number) {
    std::istringstream fields(line);
    SeriesRow row{};
    std::string field;
    std::size_t k = 0;
    for (; k < row.size() && std::getline(fields, field, ','); ++k) {
      try {
        row[k] = std::stod(field);
      } catch (const std::exception&) {
        throw std::runtime_error(path.string() + ":" + std::to_string(number) + ": column '" +
                                 kSeriesColumns[k].name + "': expected a number, got '" + field + "'");
      }
    }
    if (k != row.size())
      throw std::runtime_error(path.string() + ":" + std::to_string(number) + ": expected " +
                               std::to_string(row.size()) + " columns");
    rows.push_back(row);
  }
  return rows;
}

SeriesWriter::SeriesWriter(const std::filesystem::path& dir, bool append) : dir_(dir) {
  const auto path = dir / "series.csv";
  const bool continued = append && std::filesystem::exists(path);
  if (continued) rows_ = read_series_csv(path);
  csv_.open(path, continued ? std::ios::app : std::ios::trunc);
  if (!csv_) throw std::runtime_error(path.string() + ": cannot write the time series");
  csv_.precision(12);
  if (!continued) csv_ << series_header() << '\n';
}

void SeriesWriter::write(const Simulation& s) {
  const SeriesRow row = measure_row(s);
  for (std::size_t k = 0; k < row.size(); ++k) csv_ << (k ? "," : "") << row[k];
  csv_ << '\n';
  csv_.flush();
  if (!csv_) throw std::runtime_error((dir_ / "series.csv").string() + ": cannot write the time series");
  rows_.push_back(row);
}

void SeriesWriter::save_h5() const {
  hdf5::silence_hdf5();
  const std::string path = (dir_ / "series.h5").string();
  const std::string temporary = path + ".partial";
  {
    hdf5::Handle file(H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) throw std::runtime_error(temporary + ": cannot create the time series file");
    hdf5::Writer<SeriesError> w{path, file};
    w.group("series");
    std::vector<double> column(rows_.size());
    for (std::size_t k = 0; k < kSeriesColumns.size(); ++k) {
      for (std::size_t r = 0; r < rows_.size(); ++r) column[r] = rows_[r][k];
      const std::string name = std::string("series/") + kSeriesColumns[k].name;
      w.doubles(name, column);
      w.attribute(name + "/unit", std::string(kSeriesColumns[k].unit));
    }
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace quicksand
