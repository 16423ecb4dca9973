#include "macro_mini_systems.hpp"

#include <toml++/toml.h>

#include <filesystem>
#include <stdexcept>

#include "model/urdf_compose.hpp"
#include "shipped_robots.hpp"
#include "toml_numbers.hpp"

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
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(path + ": " + std::string(e.description()));
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<ShippedMacroMini> out;
  for (const auto& [key, node] : tbl) {
    ShippedMacroMini s;
    s.name = std::string(key.str());
    const std::string where = path + ": [" + s.name + "]";
    const toml::table* t = node.as_table();
    if (!t) throw std::runtime_error(where + " is not a table");
    auto text = [&](const char* field) {
      const auto v = (*t)[field].value<std::string>();
      if (!v) throw std::runtime_error(where + ": missing string field '" + field + "'");
      return *v;
    };
    auto vec3 = [&](const char* field) {
      const toml::array* a = (*t)[field].as_array();
      if (!a) return Eigen::Vector3d(Eigen::Vector3d::Zero());
      const Eigen::VectorXd v = detail::tomlNumbers(*a, where + "." + field);
      if (v.size() != 3) throw std::runtime_error(where + "." + field + " needs 3 numbers");
      return Eigen::Vector3d(v);
    };
    s.description = (*t)["description"].value_or(std::string());
    s.macro_path = (dir / text("macro")).string();
    s.mini_path = (dir / text("mini")).string();
    s.tip = text("tip");
    s.task = (*t)["task"].value_or(std::string("full"));
    s.point = vec3("point");
    const toml::array* q = (*t)["nominal_q"].as_array();
    if (!q) throw std::runtime_error(where + ": missing array field 'nominal_q'");
    s.nominal_q = detail::tomlNumbers(*q, where + ".nominal_q");
    s.spec.name = s.name;
    s.spec.macro_source = s.macro_path;
    s.spec.mini_source = s.mini_path;
    try {
      s.spec.macro_urdf_xml = readUrdfFile(s.macro_path);
      s.spec.mini_urdf_xml = readUrdfFile(s.mini_path);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
    s.spec.mount_link = text("mount_link");
    s.spec.mount_xyz = vec3("mount_xyz");
    s.spec.mount_R = rotationFromRpy(vec3("mount_rpy"));
    out.push_back(s);
  }
  return out;
}

std::vector<ShippedMacroMini> loadShippedMacroMini() {
  return loadShippedMacroMini(systemsDirectory() + "/macro_mini.toml");
}

ShippedMacroMini findShippedMacroMini(const std::string& name) {
  std::string names;
  for (auto& s : loadShippedMacroMini()) {
    if (s.name == name) return s;
    names += (names.empty() ? "" : ", ") + s.name;
  }
  throw std::invalid_argument("'" + name + "' is not a shipped macro/mini system (" + names + ")");
}

MacroMiniModel loadMacroMini(const ShippedMacroMini& shipped, const ModelOptions& options) {
  MacroMiniModel m;
  m.shipped = shipped;
  m.system = composeMacroMini(shipped.spec);
  m.model = std::make_shared<RobotModel>(RobotModel::fromUrdfString(m.system.urdf_xml, shipped.name, options));
  m.partition = partitionCoordinates(*m.model);
  if (shipped.nominal_q.size() != m.model->nq())
    throw std::invalid_argument(shipped.name + ": nominal_q has " + std::to_string(shipped.nominal_q.size()) +
                                " values; the system has " + std::to_string(m.model->nq()) + " coordinates");
  return m;
}

}  // namespace opspace
