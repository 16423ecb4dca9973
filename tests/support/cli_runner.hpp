#pragma once
// Runs the `opspace` executable as a separate process (the way a user does) and reads its
// JSON output. Shared by the CLI tests and the cross-checks against third-party libraries.

#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <opspace/studies/csv_table.hpp>
#include <string>
#include <vector>

namespace opspace::test {

struct CliResult {
  int code = -1;     ///< exit code (-1 if the process did not exit normally)
  std::string out;   ///< stdout
  std::string err;   ///< stderr
};

/// Runs `<cli> <args>` through the shell; `args` must be shell-quoted by the caller.
CliResult runCli(const std::string& cli, const std::string& args);

/// Single-quotes a string for the shell (file names with spaces, as in third-party packages).
std::string shellQuote(const std::string& s);

/// A JSON list of rows as a matrix, or a flat list as a column vector.
Eigen::MatrixXd jsonMatrix(const nlohmann::json& j);

/// Comma-separated, 17 significant digits: the form `--q=` expects.
std::string csv(const Eigen::VectorXd& v);

/// A numeric CSV file with a header row (studies/engine/csv_table).
using Csv = studies::CsvTable;
inline Csv readCsv(const std::string& path) { return studies::readCsvTable(path); }

}  // namespace opspace::test
