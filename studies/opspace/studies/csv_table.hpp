#pragma once
// A numeric CSV table with a header row ("inf" and "-inf" allowed): the study and simulation
// outputs, read back by the paper job's checks and by the tests.

#include <string>
#include <vector>

namespace opspace::studies {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  /// Throws std::runtime_error for an unknown column.
  size_t column(const std::string& name) const;
  double at(size_t row, const std::string& name) const { return rows.at(row).at(column(name)); }
  std::vector<double> values(const std::string& name) const;  ///< the whole column
  bool has(const std::string& name) const;
};

/// Throws std::runtime_error naming the file for a missing file or a non-numeric cell.
CsvTable readCsvTable(const std::string& path);

}  // namespace opspace::studies
