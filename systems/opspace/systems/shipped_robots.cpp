#include <opspace/systems/shipped_robots.hpp>
#include <opspace/errors.hpp>

#include <opspace/systems/detail/registry_toml.hpp>

#include <toml++/toml.h>

#include <opspace/io/data_directory.hpp>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace opspace {

std::string systemsDirectory() {
  if (const char* env = std::getenv("OPSPACE_SYSTEMS_DIR"); env && *env) return env;
  return (dataDirectory() / "systems").string();
}

std::vector<ShippedRobot> loadShippedRobots(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<ShippedRobot> robots;
  detail::forEachRegistryEntry(path, [&](const std::string& name, const std::string& where, const toml::table& t) {
    ShippedRobot r;
    r.name = name;
    r.urdf_path = (dir / detail::requiredText(t, "urdf", where)).string();
    r.tip = detail::requiredText(t, "tip", where);
    r.task = t["task"].value_or(std::string("full"));
    r.point = detail::optionalVec3(t, "point", where);
    r.nominal_q = detail::requiredNumbers(t, "nominal_q", where);
    robots.push_back(r);
  });
  return robots;
}

std::vector<ShippedRobot> loadShippedRobots() {
  return loadShippedRobots(systemsDirectory() + "/robots.toml");
}

ShippedRobot findShippedRobot(const std::string& name) {
  return detail::findByName(loadShippedRobots(), name, "robot");
}

std::string resolveRobot(const std::string& name_or_path) {
  std::string names;
  for (const auto& r : loadShippedRobots()) {
    if (r.name == name_or_path) return r.urdf_path;
    names += (names.empty() ? "" : ", ") + r.name;
  }
  if (std::filesystem::is_regular_file(name_or_path)) return name_or_path;
  throw BadInput("'" + name_or_path +
                              "' is neither a shipped robot (" + names + ") nor a URDF file");
}

}  // namespace opspace
