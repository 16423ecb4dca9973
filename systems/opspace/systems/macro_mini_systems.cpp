#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/errors.hpp>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <cmath>
#include <stdexcept>

#include <Simbody.h>

#include <opspace/model/detail/urdf_compose.hpp>
#include <opspace/compute.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/io/detail/toml_reader.hpp>
#include <opspace/systems/detail/find_by_name.hpp>
#include <opspace/systems/detail/registry_entries.hpp>

namespace opspace {

OperationalPoint ShippedMacroMini::operationalPoint() const {
  OperationalPoint p;
  p.link = MacroMiniSystem::kMiniPrefix + tip;
  p.p_L = point;
  p.task = TaskSelection::parse(task);
  return p;
}

OperationalPoint ShippedMacroMini::miniPoint() const {
  OperationalPoint p = operationalPoint();
  p.link = tip;
  return p;
}

namespace detail {

ShippedMacroMini parseMacroMiniEntry(const TomlReader& reader, const std::filesystem::path& dir, const std::string& name,
                                     const toml::table& t) {
  const std::string sec = "[" + name + "]";
  reader.onlyKeys(t, sec, {"description", "macro", "mini", "tip", "task", "point", "nominal_q", "mount_link",
                           "mount_xyz", "mount_rpy"});
  ShippedMacroMini s;
  s.name = name;
  s.description = reader.string(t, sec, "description").value_or("");
  s.macro_path = (dir / reader.requiredString(t, sec, "macro")).string();
  s.mini_path = (dir / reader.requiredString(t, sec, "mini")).string();
  s.tip = reader.requiredString(t, sec, "tip");
  s.task = reader.string(t, sec, "task").value_or("full");
  try {
    (void)TaskSelection::parse(s.task);
  } catch (const std::invalid_argument& e) {
    reader.fail(t.get("task"), sec + " task", e.what());
  }
  s.point = reader.vec3(t, sec, "point", Eigen::Vector3d::Zero());
  s.nominal_q = reader.requiredNumbers(t, sec, "nominal_q");
  s.spec.name = s.name;
  s.spec.macro_source = s.macro_path;
  s.spec.mini_source = s.mini_path;
  try {
    s.spec.macro_urdf_xml = readUrdfFile(s.macro_path);
  } catch (const std::invalid_argument& e) {
    reader.fail(t.get("macro"), sec + " macro", e.what());
  }
  try {
    s.spec.mini_urdf_xml = readUrdfFile(s.mini_path);
  } catch (const std::invalid_argument& e) {
    reader.fail(t.get("mini"), sec + " mini", e.what());
  }
  s.spec.mount_link = reader.requiredString(t, sec, "mount_link");
  s.spec.mount_xyz = reader.vec3(t, sec, "mount_xyz", Eigen::Vector3d::Zero());
  s.spec.mount_R = rotationFromRpy(reader.vec3(t, sec, "mount_rpy", Eigen::Vector3d::Zero()));
  return s;
}

}  // namespace detail

std::vector<ShippedMacroMini> loadShippedMacroMini(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<ShippedMacroMini> out;
  const detail::TomlReader reader(path);
  reader.forEachEntry(detail::TomlReader::parseFile(path), [&](const std::string& name, const toml::table& t) {
    out.push_back(detail::parseMacroMiniEntry(reader, dir, name, t));
  });
  return out;
}

std::vector<ShippedMacroMini> loadShippedMacroMini() {
  return loadShippedMacroMini(systemsDirectory() + "/macro_mini.toml");
}

ShippedMacroMini findShippedMacroMini(const std::string& name) {
  return detail::findByName(loadShippedMacroMini(), name, "macro/mini system");
}

ShippedMacroMini macroMiniFromCombinedUrdf(const std::string& urdf_path, const std::string& mini_first_joint,
                                           const std::string& tip, const Eigen::Vector3d& point, const std::string& task) {
  ShippedMacroMini s;
  s.spec = splitMacroMini(readUrdfFile(urdf_path), mini_first_joint, urdf_path);
  s.name = std::filesystem::path(urdf_path).stem().string();
  s.spec.name = s.name;
  s.description = urdf_path + " split at joint '" + mini_first_joint + "' (the mini: its subtree)";
  s.macro_path = s.mini_path = urdf_path;
  s.tip = tip;
  s.point = point;
  s.task = task;
  try {
    (void)TaskSelection::parse(task);
  } catch (const std::invalid_argument& e) {
    throw BadInput("--task: " + std::string(e.what()));
  }
  const RobotModel mini = RobotModel::fromUrdfString(s.spec.mini_urdf_xml, s.spec.mini_source);
  if (!mini.hasLink(tip)) {
    std::string links;
    for (const auto& l : mini.linkNames()) links += (links.empty() ? "" : ", ") + l;
    throw BadInput(urdf_path + ": --tip: '" + tip + "' is not a link of the mini (the subtree of '" + mini_first_joint +
                   "': " + links + ")");
  }
  const RobotModel combined = RobotModel::fromUrdfString(composeMacroMini(s.spec).urdf_xml, s.name);
  const Eigen::VectorXd lo = combined.lowerLimits(), hi = combined.upperLimits();
  s.nominal_q = Eigen::VectorXd::Zero(combined.nq());
  for (Eigen::Index i = 0; i < s.nominal_q.size(); ++i) {
    if (std::isfinite(lo(i)) && s.nominal_q(i) < lo(i)) s.nominal_q(i) = lo(i);
    if (std::isfinite(hi(i)) && s.nominal_q(i) > hi(i)) s.nominal_q(i) = hi(i);
  }
  return s;
}

MacroMiniModel loadMacroMini(const ShippedMacroMini& shipped, const ModelOptions& options) {
  MacroMiniModel m;
  m.shipped = shipped;
  m.system = composeMacroMini(shipped.spec);
  m.model = std::make_shared<RobotModel>(RobotModel::fromUrdfString(m.system.urdf_xml, shipped.name, options));
  m.partition = partitionCoordinates(*m.model);
  if (shipped.nominal_q.size() != m.model->nq())
    throw BadInput(shipped.name + ": nominal_q has " + std::to_string(shipped.nominal_q.size()) +
                                " values; the system has " + std::to_string(m.model->nq()) + " coordinates");
  return m;
}

MiniAlone miniAloneAt(const MacroMiniModel& mm, const Eigen::VectorXd& q) {
  SimTK::State s = mm.model->defaultState();
  mm.model->setState(s, q, Eigen::VectorXd::Zero(mm.model->nv()));
  OperationalPoint mount;
  mount.link = mm.system.mount_link;
  mount.p_L = mm.shipped.spec.mount_xyz;
  TaskKinematics tk;
  computeTaskKinematics(*mm.model, s, mount, tk);
  Eigen::VectorXd q_mini(static_cast<Eigen::Index>(mm.partition.mini.size()));
  for (size_t i = 0; i < mm.partition.mini.size(); ++i) q_mini(static_cast<Eigen::Index>(i)) = q(mm.partition.mini[i]);
  return {RobotModel::fromUrdfString(miniAloneUrdf(mm.shipped.spec, tk.R_BL * mm.shipped.spec.mount_R, tk.p_BP),
                                     mm.shipped.name + " mini alone"),
          q_mini};
}

std::vector<int> splitCoordinateIndex(const RobotModel& whole, const RobotModel& composed) {
  std::vector<int> idx;
  const auto& names = composed.coordinateNames();
  for (const auto& n : whole.coordinateNames()) {
    int found = -1;
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == MacroMiniSystem::kMacroPrefix + n || names[i] == MacroMiniSystem::kMiniPrefix + n) found = static_cast<int>(i);
    if (found < 0) throw BadInput(whole.name() + ": coordinate '" + n + "' is missing from the split system");
    idx.push_back(found);
  }
  if (idx.size() != names.size()) throw BadInput(whole.name() + ": the split system has other coordinates than the file");
  return idx;
}

SplitCheck checkSplit(const RobotModel& whole, const MacroMiniModel& mm, const Eigen::VectorXd& q) {
  if (q.size() != mm.model->nq())
    throw BadInput("split check: q has " + std::to_string(q.size()) + " values; " + mm.shipped.name + " has " +
                   std::to_string(mm.model->nq()) + " coordinates");
  const std::vector<int> idx = splitCoordinateIndex(whole, *mm.model);
  Eigen::VectorXd q_file(whole.nq());
  for (size_t i = 0; i < idx.size(); ++i) q_file(static_cast<Eigen::Index>(i)) = q(idx[i]);
  const Model split_api(mm.model, {mm.shipped.operationalPoint()});
  Data split_data(split_api);
  compute(split_api, split_data, q, Eigen::VectorXd::Zero(mm.model->nv()));
  const Model whole_api = Model::referencing(whole, {mm.shipped.miniPoint()});
  Data whole_data(whole_api);
  compute(whole_api, whole_data, q_file, Eigen::VectorXd::Zero(whole.nv()));
  const Eigen::MatrixXd& A = split_data.result().joint.A;
  const Eigen::MatrixXd& J = split_data.result().task.J;
  Eigen::MatrixXd A_file(A.rows(), A.cols()), J_file(J.rows(), J.cols());
  for (size_t i = 0; i < idx.size(); ++i) {
    J_file.col(idx[i]) = whole_data.result().task.J.col(static_cast<Eigen::Index>(i));
    for (size_t j = 0; j < idx.size(); ++j)
      A_file(idx[i], idx[j]) = whole_data.result().joint.A(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  }
  SplitCheck c;
  c.A = (A - A_file).cwiseAbs().maxCoeff() / std::max(1e-300, A_file.cwiseAbs().maxCoeff());
  c.J = (J - J_file).cwiseAbs().maxCoeff() / std::max(1e-300, J_file.cwiseAbs().maxCoeff());
  const TaskKinematics& ts = split_data.result().task;
  const TaskKinematics& tw = whole_data.result().task;
  c.pose = (ts.p_BP - tw.p_BP).norm() + (ts.R_BL - tw.R_BL).cwiseAbs().maxCoeff();
  return c;
}

}  // namespace opspace
