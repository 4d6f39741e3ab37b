// Reads a run's series.csv (docs/run_directory.md): a header of column names, then one row of
// numbers per output step. A run still writing may have left its last line unfinished: that line
// is not read. Bad input throws RunReadError naming the file, the line and the column.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "render/run_reader.hpp"

namespace quicksand::render {

struct SeriesTable {
  std::filesystem::path file;
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;  // columns[c][row]

  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  // Throws RunReadError naming the file when it has no column `name`.
  const std::vector<double>& column(const std::string& name) const;
  // The row whose step is nearest `step` (the first of two as near); 0 for an empty table.
  std::size_t row_at_step(long long step) const;
};

SeriesTable read_series(const std::filesystem::path& csv);

}  // namespace quicksand::render
