// render/detail/csv_table.hpp
// A numeric CSV table with one header row, read into columns by name, for the readers of other
// commands' tables (beatsim compare's force_deflection.csv, convergence.csv). Private to render/.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace beatsim::render::detail {

struct CsvTable {
  std::filesystem::path file;
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;  // columns[c][row]
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  // The column called name; throws std::invalid_argument naming the file and the column.
  const std::vector<double>& column(const std::string& name) const;
};

// Throws std::invalid_argument naming the file and line for a missing file, a missing header, a
// row of the wrong width or a cell that is not a finite number.
CsvTable read_csv_table(const std::filesystem::path& file);

}  // namespace beatsim::render::detail
