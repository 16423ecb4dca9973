#pragma once
// The one CSV writer of every table opspace writes (trajectories, study samples, theorem and
// summary tables). A header row, then rows with exactly one cell per column:
//   numbers  the shortest text that reads back as the same double (std::to_chars), "inf" and
//            "-inf" for infinities, an empty cell for NaN: "nan" is never written;
//   text     as is, quoted ("...", quotes doubled) when it holds a comma, a quote or a newline.
// readCsvTable (<opspace/studies/csv_table.hpp>) reads the numeric tables back.
//
//   opspace::CsvWriter csv(file, {"robot", "n", "cond"});
//   csv.cell("panda").cell(7).cell(12.5).endRow();

#include <Eigen/Core>
#include <iosfwd>
#include <string>
#include <vector>

namespace opspace {

/// Appends v's CSV text to `out` (the rules above).
void appendCsvNumber(std::string& out, double v);

class CsvWriter {
 public:
  /// Writes the header. Throws BadInput for no columns or a column name that needs quoting.
  CsvWriter(std::ostream& out, std::vector<std::string> columns);

  CsvWriter& cell(double v);
  CsvWriter& cell(int v) { return cell(static_cast<long long>(v)); }
  CsvWriter& cell(long v) { return cell(static_cast<long long>(v)); }
  CsvWriter& cell(long long v);
  CsvWriter& cell(const std::string& text);
  CsvWriter& cell(const char* text) { return cell(std::string(text)); }
  /// Every entry of v, one cell each.
  CsvWriter& cells(const Eigen::VectorXd& v);
  /// An empty cell (a quantity that does not exist for this row).
  CsvWriter& empty();
  /// Ends the row; throws std::logic_error when it does not have one cell per column.
  void endRow();

  const std::vector<std::string>& columns() const { return columns_; }
  long rows() const { return rows_; }

 private:
  void separator();
  std::ostream& out_;
  std::vector<std::string> columns_;
  std::string row_;
  size_t cells_ = 0;
  long rows_ = 0;
};

}  // namespace opspace
