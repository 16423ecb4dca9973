#include <opspace/systems/multi_arm_systems.hpp>

#include <filesystem>
#include <stdexcept>

#include <opspace/model/detail/urdf_compose.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/io/detail/toml_reader.hpp>
#include <opspace/systems/detail/find_by_name.hpp>
#include <opspace/systems/detail/registry_entries.hpp>

namespace opspace {

namespace detail {

ShippedMultiArm parseMultiArmEntry(const TomlReader& reader, const std::filesystem::path& dir, const std::string& name,
                                   const toml::table& t) {
  const std::string sec = "[" + name + "]";
  reader.onlyKeys(t, sec, {"description", "task", "object_mass", "object_size", "object_point", "planar",
                           "object_xyz", "object_rpy", "gravity", "arm"});
  ShippedMultiArm s;
  s.name = name;
  s.description = reader.string(t, sec, "description").value_or("");
  const std::string task = reader.string(t, sec, "task").value_or("full");
  try {
    s.task = TaskSelection::parse(task);
  } catch (const std::invalid_argument& e) {
    reader.fail(t.get("task"), sec + " task", e.what());
  }
  s.spec.name = s.name;
  s.spec.object.mass = reader.positive(t, sec, "object_mass", 1.0);
  s.spec.object.size = reader.requiredNumbers(t, sec, "object_size", 3);
  s.spec.object.point = reader.requiredNumbers(t, sec, "object_point", 3);
  s.spec.object.planar = reader.boolean(t, sec, "planar").value_or(false);
  s.p_WO = reader.requiredNumbers(t, sec, "object_xyz", 3);
  s.R_WO = rotationFromRpy(reader.requiredNumbers(t, sec, "object_rpy", 3));
  s.gravity = reader.vec3(t, sec, "gravity", s.gravity);
  const toml::node* arms = t.get("arm");
  if (!arms || !arms->is_array_of_tables() || arms->as_array()->empty())
    reader.fail(arms ? arms : &t, "[[" + name + ".arm]]", "required: one table per arm");
  for (const toml::node& node : *arms->as_array()) {
    const toml::table& a = *node.as_table();
    const std::string as = "[[" + name + ".arm]]";
    reader.onlyKeys(a, as, {"urdf", "tip", "base_xyz", "base_rpy", "grasp_xyz", "grasp_rpy", "q_guess"});
    ArmMount m;
    m.source = (dir / reader.requiredString(a, as, "urdf")).string();
    try {
      m.urdf_xml = readUrdfFile(m.source);
    } catch (const std::invalid_argument& e) {
      reader.fail(a.get("urdf"), as + " urdf", e.what());
    }
    m.tip_link = reader.requiredString(a, as, "tip");
    m.p_base = reader.requiredNumbers(a, as, "base_xyz", 3);
    m.R_base = rotationFromRpy(reader.requiredNumbers(a, as, "base_rpy", 3));
    m.p_grasp = reader.requiredNumbers(a, as, "grasp_xyz", 3);
    m.R_grasp = rotationFromRpy(reader.requiredNumbers(a, as, "grasp_rpy", 3));
    m.q_guess = reader.requiredNumbers(a, as, "q_guess");
    s.spec.arms.push_back(m);
  }
  return s;
}

}  // namespace detail

std::vector<ShippedMultiArm> loadShippedMultiArm(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<ShippedMultiArm> out;
  const detail::TomlReader reader(path);
  reader.forEachEntry(detail::TomlReader::parseFile(path), [&](const std::string& name, const toml::table& t) {
    out.push_back(detail::parseMultiArmEntry(reader, dir, name, t));
  });
  return out;
}

std::vector<ShippedMultiArm> loadShippedMultiArm() { return loadShippedMultiArm(systemsDirectory() + "/multi_arm.toml"); }

ShippedMultiArm findShippedMultiArm(const std::string& name) {
  return detail::findByName(loadShippedMultiArm(), name, "multi-arm system");
}

}  // namespace opspace
