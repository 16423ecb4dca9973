#include "multi_arm_systems.hpp"

#include <toml++/toml.h>

#include <filesystem>
#include <stdexcept>

#include "model/urdf_compose.hpp"
#include "shipped_robots.hpp"
#include "toml_numbers.hpp"

namespace opspace {

namespace {
Eigen::VectorXd numbersOf(const toml::table& t, const char* field, const std::string& where, int expected) {
  const toml::array* a = t[field].as_array();
  if (!a) throw std::runtime_error(where + ": missing array field '" + field + "'");
  const Eigen::VectorXd v = detail::tomlNumbers(*a, where + "." + field);
  if (expected >= 0 && v.size() != expected)
    throw std::runtime_error(where + "." + field + " needs " + std::to_string(expected) + " numbers");
  return v;
}
std::string textOf(const toml::table& t, const char* field, const std::string& where) {
  const auto v = t[field].value<std::string>();
  if (!v) throw std::runtime_error(where + ": missing string field '" + field + "'");
  return *v;
}
}  // namespace

std::vector<ShippedMultiArm> loadShippedMultiArm(const std::string& path) {
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(path + ": " + std::string(e.description()));
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<ShippedMultiArm> out;
  for (const auto& [key, node] : tbl) {
    ShippedMultiArm s;
    s.name = std::string(key.str());
    const std::string where = path + ": [" + s.name + "]";
    const toml::table* t = node.as_table();
    if (!t) throw std::runtime_error(where + " is not a table");
    s.description = (*t)["description"].value_or(std::string());
    s.task = TaskSelection::parse((*t)["task"].value_or(std::string("full")));
    s.spec.name = s.name;
    s.spec.object.mass = (*t)["object_mass"].value_or(1.0);
    s.spec.object.size = numbersOf(*t, "object_size", where, 3);
    s.spec.object.point = numbersOf(*t, "object_point", where, 3);
    s.spec.object.planar = (*t)["planar"].value_or(false);
    s.p_WO = numbersOf(*t, "object_xyz", where, 3);
    s.R_WO = rotationFromRpy(numbersOf(*t, "object_rpy", where, 3));
    if ((*t)["gravity"].as_array()) s.gravity = numbersOf(*t, "gravity", where, 3);
    const toml::array* arms = (*t)["arm"].as_array();
    if (!arms) throw std::runtime_error(where + ": missing [[" + s.name + ".arm]] tables");
    for (size_t k = 0; k < arms->size(); ++k) {
      const toml::table* a = (*arms)[k].as_table();
      const std::string aw = where + " arm " + std::to_string(k + 1);
      if (!a) throw std::runtime_error(aw + " is not a table");
      ArmMount m;
      m.source = (dir / textOf(*a, "urdf", aw)).string();
      try {
        m.urdf_xml = readUrdfFile(m.source);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(aw + ": " + e.what());
      }
      m.tip_link = textOf(*a, "tip", aw);
      m.p_base = numbersOf(*a, "base_xyz", aw, 3);
      m.R_base = rotationFromRpy(numbersOf(*a, "base_rpy", aw, 3));
      m.p_grasp = numbersOf(*a, "grasp_xyz", aw, 3);
      m.R_grasp = rotationFromRpy(numbersOf(*a, "grasp_rpy", aw, 3));
      m.q_guess = numbersOf(*a, "q_guess", aw, -1);
      s.spec.arms.push_back(m);
    }
    out.push_back(s);
  }
  return out;
}

std::vector<ShippedMultiArm> loadShippedMultiArm() { return loadShippedMultiArm(systemsDirectory() + "/multi_arm.toml"); }

ShippedMultiArm findShippedMultiArm(const std::string& name) {
  std::string names;
  for (auto& s : loadShippedMultiArm()) {
    if (s.name == name) return s;
    names += (names.empty() ? "" : ", ") + s.name;
  }
  throw std::invalid_argument("'" + name + "' is not a shipped multi-arm system (" + names + ")");
}

}  // namespace opspace
