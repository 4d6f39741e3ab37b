// The run's time series: one row of measurements every k steps, appended to series.csv as it
// goes (a log that survives a crash) and written whole to series.h5 (HDF5, one dataset per
// column with its unit) at every checkpoint and at the end.
#pragma once

#include <array>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/simulation.hpp"

namespace quicksand {

struct SeriesColumn {
  const char* name;
  const char* unit;  // "1" for dimensionless
};

// Strains are relative to the box's reference lengths (the stage's start; compression positive).
// `cycle`: the cycles of a cyclic shear since its start (fractional; 0 in any other stage).
// `water`: what the pore parts store (sum W_P, the layer's included; 0 dry), `drained`: what has
// left through drained walls (negative where more came in): their sum stays the water at the
// mesh's build.
inline constexpr std::array<SeriesColumn, 31> kSeriesColumns{{
    {"step", "1"}, {"time", "s"}, {"eps_z", "1"}, {"eps_v", "1"}, {"eps_v_cells", "1"},
    {"p", "Pa"}, {"q", "Pa"}, {"p_eff", "Pa"}, {"q_eff", "Pa"}, {"u_b", "Pa"}, {"cn", "1"},
    {"cn_mech", "1"}, {"inverted_cells", "1"}, {"e_kin", "J"}, {"e_contact", "J"}, {"e_pore", "J"},
    {"max_overlap_ratio", "1"}, {"sigma_x_min", "Pa"}, {"sigma_x_max", "Pa"}, {"sigma_y_min", "Pa"},
    {"sigma_y_max", "Pa"}, {"sigma_z_min", "Pa"}, {"sigma_z_max", "Pa"}, {"lx", "m"}, {"ly", "m"},
    {"lz", "m"}, {"cycle", "1"}, {"water", "m^3"}, {"drained", "m^3"},
    {"remeshes", "1"}, {"water_balance", "1"}}};

std::string series_header();  // the column names, comma-separated

using SeriesRow = std::array<double, kSeriesColumns.size()>;

// The measurements of one row (docs/physics.md section 4) of the state after its last force evaluation.
SeriesRow measure_row(const Simulation& s);

// Where a continued series picks up: the checkpoint's step, and whether a row at that step is one
// the uninterrupted run writes too (false: the interrupted run's last row, off the interval).
struct SeriesResume {
  std::int64_t step = 0;
  bool keep_at_step = true;
};

class SeriesWriter {
 public:
  // Starts the directory's series, or continues it from `resume`: the rows after its step are
  // dropped (a run killed after its last checkpoint wrote them, and the continuation writes them
  // again), a half-written last line with them, and the rest is read back for series.h5.
  SeriesWriter(const std::filesystem::path& dir, std::optional<SeriesResume> resume);
  void write(const SeriesRow& row);  // a row measure_row made
  void save_h5() const;  // series.h5, written under a temporary name and renamed
  const std::vector<SeriesRow>& rows() const { return rows_; }

 private:
  std::filesystem::path dir_;
  std::ofstream csv_;
  std::vector<SeriesRow> rows_;
};

// Reads a series.csv back (std::runtime_error naming the file and line on anything else).
std::vector<SeriesRow> read_series_csv(const std::filesystem::path& path);

}  // namespace quicksand
