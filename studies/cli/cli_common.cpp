#include "cli_common.hpp"

#include <iomanip>
#include <iostream>

#include <opspace/io/detail/json_eigen.hpp>
#include <opspace/io/number_list.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/systems/system_registry.hpp>
#include <opspace/studies/usage_error.hpp>
#include <opspace/studies/detail/run_folder.hpp>

namespace opspace::studies::cli {

std::ostream& textOut(bool json) {
  static std::ostream sink(nullptr);  // no buffer: everything written is dropped
  return json ? sink : std::cout;
}

void printJson(const nlohmann::json& j) { std::cout << std::setprecision(17) << j.dump(2) << "\n"; }

RobotModel loadRobot(const RobotArgs& a, std::string& path) {
  ModelOptions options;
  const Eigen::VectorXd gravity = parseNumberList(a.gravity, "--gravity");
  if (gravity.size() != 3) throw UsageError("--gravity needs 3 values");
  options.gravity = gravity;
  if (a.fixed == "merge") options.fixed_joints = FixedJointPolicy::Merge;
  else if (a.fixed == "weld") options.fixed_joints = FixedJointPolicy::Weld;
  else throw UsageError("--fixed-joints: expected merge or weld, got '" + a.fixed + "'");
  path = SystemRegistry::withFiles(a.systems_files).resolveRobot(a.robot);
  RobotModel model = RobotModel::fromUrdfFile(path, options);
  reportWarnings(model);
  return model;
}

OperationalPoint parsePoint(const RobotModel& model, const std::string& path, const PointArgs& a) {
  OperationalPoint point;
  point.link = a.tip;
  const Eigen::VectorXd p = parseNumberList(a.point, "--point");
  if (p.size() != 3) throw UsageError("--point needs 3 values, got " + std::to_string(p.size()));
  point.p_L = p;
  point.task = TaskSelection::parse(a.task);
  if (!model.hasLink(point.link)) {
    std::string links;
    for (const auto& l : model.linkNames()) links += (links.empty() ? "" : ", ") + l;
    throw UsageError("--tip: unknown link '" + point.link + "' in " + path + " (links: " + links + ")");
  }
  return point;
}

CLI::Option* addSystemsOption(CLI::App& sub, std::vector<std::string>& files) {
  return sub.add_option("--systems", files, "A registry of your own robots and systems (docs/systems.md); repeatable")
      ->expected(1)
      ->allow_extra_args(false)  // one file per --systems: a positional after it is not a second file
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

nlohmann::json systemsFilesJson(const std::vector<std::string>& absolute_files) {
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : absolute_files) files.push_back({{"file", f}, {"fnv1a64", fileHash(f)}});
  return files;
}

int coordinateIndex(const RobotModel& model, const std::string& name_or_index, const std::string& option) {
  const auto& names = model.coordinateNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name_or_index) return static_cast<int>(i);
  std::string list;
  for (size_t i = 0; i < names.size(); ++i) list += (i ? ", " : "") + std::to_string(i) + " " + names[i];
  const bool digits = !name_or_index.empty() && name_or_index.size() < 10 &&
                      name_or_index.find_first_not_of("0123456789") == std::string::npos;
  if (digits) {
    const int k = std::stoi(name_or_index);
    if (k < static_cast<int>(names.size())) return k;
    throw UsageError(option + ": index " + name_or_index + " is beyond the last coordinate (0-based: " + list + ")");
  }
  throw UsageError(option + ": '" + name_or_index + "' is neither a coordinate name nor a 0-based index (" + list + ")");
}

nlohmann::json reportWarnings(const RobotModel& model) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& w : model.warnings()) {
    std::cerr << "opspace: warning: " << w.message() << "\n";
    out.push_back(w.message());
  }
  return out;
}

void printMatrix(std::ostream& os, const std::string& name, const Eigen::MatrixXd& m) {
  os << name << " (" << m.rows() << "x" << m.cols() << "):\n";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    os << "  ";
    for (Eigen::Index j = 0; j < m.cols(); ++j) os << std::setw(16) << m(i, j);
    os << "\n";
  }
}

void printVector(std::ostream& os, const std::string& name, const Eigen::VectorXd& v) {
  os << name << ":";
  for (Eigen::Index i = 0; i < v.size(); ++i) os << " " << v(i);
  os << "\n";
}

nlohmann::json invarianceJson(const RepresentationInvariance& r) {
  nlohmann::json j;
  j["status"] = r.status();
  j["margin"] = toJson(r.margin);
  if (r.status() == "ok" || r.status() == "FAILED")
    for (const auto& [name, c] : r.checks())
      j[name] = {{"residual", toJson(c.residual)}, {"tolerance", toJson(c.tolerance)}, {"passed", c.passed()}};
  return j;
}

}  // namespace opspace::studies::cli
