#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/errors.hpp>

#include <filesystem>
#include <stdexcept>

#include <Simbody.h>

#include <opspace/model/detail/urdf_compose.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/systems/detail/registry_toml.hpp>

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

std::vector<ShippedMacroMini> loadShippedMacroMini(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<ShippedMacroMini> out;
  detail::forEachRegistryEntry(path, [&](const std::string& name, const std::string& where, const toml::table& t) {
    ShippedMacroMini s;
    s.name = name;
    s.description = t["description"].value_or(std::string());
    s.macro_path = (dir / detail::requiredText(t, "macro", where)).string();
    s.mini_path = (dir / detail::requiredText(t, "mini", where)).string();
    s.tip = detail::requiredText(t, "tip", where);
    s.task = t["task"].value_or(std::string("full"));
    s.point = detail::optionalVec3(t, "point", where);
    s.nominal_q = detail::requiredNumbers(t, "nominal_q", where);
    s.spec.name = s.name;
    s.spec.macro_source = s.macro_path;
    s.spec.mini_source = s.mini_path;
    try {
      s.spec.macro_urdf_xml = readUrdfFile(s.macro_path);
      s.spec.mini_urdf_xml = readUrdfFile(s.mini_path);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
    s.spec.mount_link = detail::requiredText(t, "mount_link", where);
    s.spec.mount_xyz = detail::optionalVec3(t, "mount_xyz", where);
    s.spec.mount_R = rotationFromRpy(detail::optionalVec3(t, "mount_rpy", where));
    out.push_back(s);
  });
  return out;
}

std::vector<ShippedMacroMini> loadShippedMacroMini() {
  return loadShippedMacroMini(systemsDirectory() + "/macro_mini.toml");
}

ShippedMacroMini findShippedMacroMini(const std::string& name) {
  return detail::findByName(loadShippedMacroMini(), name, "macro/mini system");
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

}  // namespace opspace
