#include "shipped_robots.hpp"

#include "toml_numbers.hpp"

#include <toml++/toml.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace opspace {

std::string systemsDirectory() {
  if (const char* env = std::getenv("OPSPACE_SYSTEMS_DIR"); env && *env) return env;
  return OPSPACE_SYSTEMS_SOURCE_DIR;
}

using detail::tomlNumbers;

std::vector<ShippedRobot> loadShippedRobots(const std::string& path) {
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(path + ": " + std::string(e.description()));
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<ShippedRobot> robots;
  for (const auto& [key, node] : tbl) {
    const std::string name(key.str());
    const std::string where = path + ": [" + name + "]";
    const toml::table* t = node.as_table();
    if (!t) throw std::runtime_error(where + " is not a table");
    ShippedRobot r;
    r.name = name;
    auto urdf = (*t)["urdf"].value<std::string>();
    auto tip = (*t)["tip"].value<std::string>();
    if (!urdf) throw std::runtime_error(where + ": missing string field 'urdf'");
    if (!tip) throw std::runtime_error(where + ": missing string field 'tip'");
    r.urdf_path = (dir / *urdf).string();
    r.tip = *tip;
    r.task = (*t)["task"].value_or(std::string("full"));
    if (const toml::array* p = (*t)["point"].as_array()) {
      const Eigen::VectorXd v = tomlNumbers(*p, where + ".point");
      if (v.size() != 3) throw std::runtime_error(where + ".point needs 3 numbers");
      r.point = v;
    }
    const toml::array* q = (*t)["nominal_q"].as_array();
    if (!q) throw std::runtime_error(where + ": missing array field 'nominal_q'");
    r.nominal_q = tomlNumbers(*q, where + ".nominal_q");
    robots.push_back(r);
  }
  return robots;
}

std::vector<ShippedRobot> loadShippedRobots() {
  return loadShippedRobots(systemsDirectory() + "/robots.toml");
}

ShippedRobot findShippedRobot(const std::string& name) {
  std::string names;
  for (auto& r : loadShippedRobots()) {
    if (r.name == name) return r;
    names += (names.empty() ? "" : ", ") + r.name;
  }
  throw std::invalid_argument("'" + name + "' is not a shipped robot (" + names + ")");
}

std::string resolveRobot(const std::string& name_or_path) {
  std::string names;
  for (const auto& r : loadShippedRobots()) {
    if (r.name == name_or_path) return r.urdf_path;
    names += (names.empty() ? "" : ", ") + r.name;
  }
  if (std::filesystem::is_regular_file(name_or_path)) return name_or_path;
  throw std::invalid_argument("'" + name_or_path +
                              "' is neither a shipped robot (" + names + ") nor a URDF file");
}

}  // namespace opspace
