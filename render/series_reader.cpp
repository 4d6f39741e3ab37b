#include "render/series_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace quicksand::render {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double number(const std::string& cell, const std::string& where) {
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (cell.empty() || end != cell.c_str() + cell.size())
    throw RunReadError(where + ": '" + cell + "' is not a number");
  return v;
}

}  // namespace

const std::vector<double>& SeriesTable::column(const std::string& name) const {
  const auto at = std::find(names.begin(), names.end(), name);
  if (at == names.end()) throw RunReadError(file.string() + ": no column '" + name + "'");
  return columns[static_cast<std::size_t>(at - names.begin())];
}

std::size_t SeriesTable::row_at_step(long long step) const {
  const std::vector<double>& steps = column("step");
  std::size_t best = 0;
  for (std::size_t r = 1; r < steps.size(); ++r)
    if (std::abs(steps[r] - static_cast<double>(step)) < std::abs(steps[best] - static_cast<double>(step))) best = r;
  return best;
}

SeriesTable read_series(const std::filesystem::path& csv) {
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw RunReadError(csv.string() + ": cannot be read (expected the run's series)");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  SeriesTable table;
  table.file = csv;
  std::stringstream lines(text);
  std::string line;
  if (!std::getline(lines, line) || line.empty())
    throw RunReadError(csv.string() + ": empty (expected a header of column names)");
  table.names = split(line);
  table.columns.resize(table.names.size());
  // Only lines that end in a newline are whole: the writer appends row by row.
  const std::size_t whole = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n');
  std::size_t offset = line.size() + 1;
  for (int number_of_line = 2; offset < whole && std::getline(lines, line); ++number_of_line) {
    offset += line.size() + 1;
    const std::vector<std::string> cells = split(line);
    const std::string where = csv.string() + ", line " + std::to_string(number_of_line);
    if (cells.size() != table.names.size())
      throw RunReadError(where + ": " + std::to_string(cells.size()) + " values, expected " +
                         std::to_string(table.names.size()) + " (one per column of the header)");
    for (std::size_t c = 0; c < cells.size(); ++c)
      table.columns[c].push_back(number(cells[c], where + ", column '" + table.names[c] + "'"));
  }
  return table;
}

}  // namespace quicksand::render
