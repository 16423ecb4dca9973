#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/errors.hpp>

#include <filesystem>
#include <stdexcept>

#include <Simbody.h>

#include <opspace/model/detail/urdf_compose.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/io/detail/toml_reader.hpp>
#include <opspace/systems/detail/find_by_name.hpp>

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
  const detail::TomlReader reader(path);
  reader.forEachEntry(detail::TomlReader::parseFile(path), [&](const std::string& name, const toml::table& t) {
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
