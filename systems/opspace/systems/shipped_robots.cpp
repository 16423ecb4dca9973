#include <opspace/systems/shipped_robots.hpp>
#include <opspace/errors.hpp>

#include <opspace/io/detail/toml_reader.hpp>
#include <opspace/systems/detail/find_by_name.hpp>
#include <opspace/systems/detail/registry_entries.hpp>
#include <opspace/dynamics/operational_point.hpp>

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

namespace detail {

ShippedRobot parseRobotEntry(const TomlReader& reader, const std::filesystem::path& dir, const std::string& name,
                             const toml::table& t) {
  const std::string sec = "[" + name + "]";
  reader.onlyKeys(t, sec, {"urdf", "tip", "task", "point", "nominal_q"});
  ShippedRobot r;
  r.name = name;
  r.urdf_path = (dir / reader.requiredString(t, sec, "urdf")).string();
  if (!std::filesystem::is_regular_file(r.urdf_path))
    reader.fail(t.get("urdf"), sec + " urdf", "'" + r.urdf_path + "' does not exist or is not a file");
  r.tip = reader.requiredString(t, sec, "tip");
  r.task = reader.string(t, sec, "task").value_or("full");
  try {
    (void)TaskSelection::parse(r.task);
  } catch (const std::invalid_argument& e) {
    reader.fail(t.get("task"), sec + " task", e.what());
  }
  r.point = reader.vec3(t, sec, "point", Eigen::Vector3d::Zero());
  r.nominal_q = reader.requiredNumbers(t, sec, "nominal_q");
  return r;
}

}  // namespace detail

std::vector<ShippedRobot> loadShippedRobots(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<ShippedRobot> robots;
  const detail::TomlReader reader(path);
  reader.forEachEntry(detail::TomlReader::parseFile(path), [&](const std::string& name, const toml::table& t) {
    robots.push_back(detail::parseRobotEntry(reader, dir, name, t));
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
