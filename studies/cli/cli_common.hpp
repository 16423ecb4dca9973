#pragma once
// Pieces shared by the subcommands: loading a robot named on the command line, the
// operational point options, and plain-text printing of matrices.

#include <Eigen/Core>
#include <iosfwd>
#include <string>

#include <nlohmann/json.hpp>
#include <vector>

#include <CLI/CLI.hpp>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_point.hpp>
#include <opspace/analysis/representation_invariance.hpp>

namespace opspace::studies::cli {

struct RobotArgs {
  std::string robot;                 ///< shipped or registered name, or URDF path
  std::vector<std::string> systems_files;  ///< --systems: user registries (docs/systems.md)
  std::string gravity = "0,0,-9.81";
  std::string fixed = "merge";
};
struct PointArgs {
  std::string tip, point = "0,0,0", task = "full";
};

/// Loads the robot (warnings to stderr); `path` receives the resolved file. Throws UsageError or
/// ModelError naming the option or the file.
RobotModel loadRobot(const RobotArgs& a, std::string& path);
/// Throws UsageError for an unknown link (listing the links) or a bad --point / --task.
OperationalPoint parsePoint(const RobotModel& model, const std::string& path, const PointArgs& a);

/// --systems FILE.toml: a registry of the user's robots and systems (docs/systems.md), one file
/// per occurrence, repeatable.
CLI::Option* addSystemsOption(CLI::App& sub, std::vector<std::string>& files);
/// The JSON of the user registries for a manifest: [{"file", "fnv1a64"}...].
nlohmann::json systemsFilesJson(const std::vector<std::string>& absolute_files);

/// A coordinate chosen on the command line: its name (model.coordinateNames(), e.g.
/// "elbow_joint") or its 0-based index. Throws UsageError naming `option` and listing the names.
int coordinateIndex(const RobotModel& model, const std::string& name_or_index, const std::string& option);

/// Prints a model's warnings on stderr ("opspace: warning: ...") and returns them, for a manifest.
nlohmann::json reportWarnings(const RobotModel& model);

void printMatrix(std::ostream& os, const std::string& name, const Eigen::MatrixXd& m);
void printVector(std::ostream& os, const std::string& name, const Eigen::VectorXd& v);

/// {"status", and per check {"residual", "tolerance", "passed"}} (checks only when computed).
nlohmann::json invarianceJson(const RepresentationInvariance& r);

/// Where a command's human-readable text goes: std::cout, or nowhere when --json asks for one
/// JSON document on stdout instead (printJson).
std::ostream& textOut(bool json);
/// One JSON document on stdout (17 significant digits; non-finite numbers are null, toJson).
void printJson(const nlohmann::json& j);

}  // namespace opspace::studies::cli
