#include "engine/io/series.hpp"

#include <hdf5.h>

#include <iterator>
#include <sstream>
#include <stdexcept>

#include "engine/io/atomic_file.hpp"
#include "engine/io/hdf5_file.hpp"
#include "engine/core/measure.hpp"
#include "engine/core/pore_water_term.hpp"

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
          max_overlap_ratio(s), b.stress(0), b.stress(1), b.stress(2),
          b.stress(3), b.stress(4), b.stress(5), b.length(0), b.length(1), b.length(2),
          b.cycle ? b.cycle->cycles(s.step, s.dt) : 0.0, pore.water, pore.drained,
          static_cast<double>(pore.remeshes), pore.water_balance};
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

namespace {

// Cuts series.csv back to the rows a continuation from `resume` keeps (rows are in step order).
void cut_series_csv(const std::filesystem::path& path, const SeriesResume& resume) {
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw std::runtime_error(path.string() + ": cannot read the time series");
  std::size_t kept = text.find('\n');
  if (kept == std::string::npos || text.compare(0, kept, series_header()) != 0)
    throw std::runtime_error(path.string() + ":1: expected the header '" + series_header() + "'");
  ++kept;
  for (std::size_t end; (end = text.find('\n', kept)) != std::string::npos; kept = end + 1) {
    double step = 0.0;
    try {
      step = std::stod(text.substr(kept, text.find(',', kept) - kept));
    } catch (const std::exception&) {
      break;  // a line the killed run left unreadable: it and all after it go
    }
    if (step > static_cast<double>(resume.step) ||
        (step == static_cast<double>(resume.step) && !resume.keep_at_step))
      break;
  }
  if (kept == text.size()) return;
  write_atomically(path, [&](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(kept)); });
}

}  // namespace

SeriesWriter::SeriesWriter(const std::filesystem::path& dir, std::optional<SeriesResume> resume)
    : dir_(dir) {
  const auto path = dir / "series.csv";
  const bool continued = resume && std::filesystem::exists(path);
  if (continued) {
    cut_series_csv(path, *resume);
    rows_ = read_series_csv(path);
  }
  csv_.open(path, continued ? std::ios::app : std::ios::trunc);
  if (!csv_) throw std::runtime_error(path.string() + ": cannot write the time series");
  csv_.precision(17);  // exact: a continued run reads its rows back for series.h5
  if (!continued) csv_ << series_header() << '\n';
}

void SeriesWriter::write(const SeriesRow& row) {
  for (std::size_t k = 0; k < row.size(); ++k) csv_ << (k ? "," : "") << row[k];
  csv_ << '\n';
  csv_.flush();
  if (!csv_) throw std::runtime_error((dir_ / "series.csv").string() + ": cannot write the time series");
  rows_.push_back(row);
}

void SeriesWriter::save_h5() const {
  hdf5::write_sealed<SeriesError>((dir_ / "series.h5").string(), [&](hdf5::Writer<SeriesError>& w) {
    w.group("series");
    std::vector<double> column(rows_.size());
    for (std::size_t k = 0; k < kSeriesColumns.size(); ++k) {
      for (std::size_t r = 0; r < rows_.size(); ++r) column[r] = rows_[r][k];
      const std::string name = std::string("series/") + kSeriesColumns[k].name;
      w.doubles(name, column);
      w.attribute(name + "/unit", std::string(kSeriesColumns[k].unit));
    }
  });
}

}  // namespace quicksand
