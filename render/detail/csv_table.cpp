// render/detail/csv_table.cpp
#include "render/detail/csv_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace beatsim::render::detail {

const std::vector<double>& CsvTable::column(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end())
    throw std::invalid_argument(file.string() + ":1: the header has no column '" + name + "'");
  return columns[static_cast<std::size_t>(it - names.begin())];
}

CsvTable read_csv_table(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot read the table");
  CsvTable t;
  t.file = file;
  std::string line;
  if (!std::getline(in, line))
    throw std::invalid_argument(file.string() + ":1: empty file, expected a header");
  {
    std::stringstream hs(line);
    for (std::string c; std::getline(hs, c, ',');) t.names.push_back(c);
  }
  t.columns.resize(t.names.size());
  for (int lineno = 2; std::getline(in, line); ++lineno) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::size_t n = 0;
    for (std::string cell; std::getline(ss, cell, ','); ++n) {
      if (n >= t.names.size())
        throw std::invalid_argument(file.string() + ":" + std::to_string(lineno) + ": more than " +
                                    std::to_string(t.names.size()) + " columns");
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(cell, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || !std::isfinite(v))
        throw std::invalid_argument(file.string() + ":" + std::to_string(lineno) + ": column '" + t.names[n] +
                                    "' value '" + cell + "' is not a finite number");
      t.columns[n].push_back(v);
    }
    if (n != t.names.size())
      throw std::invalid_argument(file.string() + ":" + std::to_string(lineno) + ": expected " +
                                  std::to_string(t.names.size()) + " columns, got " + std::to_string(n));
  }
  return t;
}

}  // namespace beatsim::render::detail
