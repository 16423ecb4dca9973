#include <opspace/systems/multi_arm_systems.hpp>

#include <filesystem>
#include <stdexcept>

#include <opspace/model/detail/urdf_compose.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/systems/detail/registry_toml.hpp>

namespace opspace {

std::vector<ShippedMultiArm> loadShippedMultiArm(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<ShippedMultiArm> out;
  detail::forEachRegistryEntry(path, [&](const std::string& name, const std::string& where, const toml::table& table) {
    const toml::table* t = &table;
    ShippedMultiArm s;
    s.name = name;
    s.description = (*t)["description"].value_or(std::string());
    s.task = TaskSelection::parse((*t)["task"].value_or(std::string("full")));
    s.spec.name = s.name;
    s.spec.object.mass = (*t)["object_mass"].value_or(1.0);
    s.spec.object.size = detail::requiredNumbers(*t, "object_size", where, 3);
    s.spec.object.point = detail::requiredNumbers(*t, "object_point", where, 3);
    s.spec.object.planar = (*t)["planar"].value_or(false);
    s.p_WO = detail::requiredNumbers(*t, "object_xyz", where, 3);
    s.R_WO = rotationFromRpy(detail::requiredNumbers(*t, "object_rpy", where, 3));
    s.gravity = detail::optionalVec3(*t, "gravity", where, s.gravity);
    const toml::array* arms = (*t)["arm"].as_array();
    if (!arms) throw std::runtime_error(where + ": missing [[" + s.name + ".arm]] tables");
    for (size_t k = 0; k < arms->size(); ++k) {
      const toml::table* a = (*arms)[k].as_table();
      const std::string aw = where + " arm " + std::to_string(k + 1);
      if (!a) throw std::runtime_error(aw + " is not a table");
      ArmMount m;
      m.source = (dir / detail::requiredText(*a, "urdf", aw)).string();
      try {
        m.urdf_xml = readUrdfFile(m.source);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(aw + ": " + e.what());
      }
      m.tip_link = detail::requiredText(*a, "tip", aw);
      m.p_base = detail::requiredNumbers(*a, "base_xyz", aw, 3);
      m.R_base = rotationFromRpy(detail::requiredNumbers(*a, "base_rpy", aw, 3));
      m.p_grasp = detail::requiredNumbers(*a, "grasp_xyz", aw, 3);
      m.R_grasp = rotationFromRpy(detail::requiredNumbers(*a, "grasp_rpy", aw, 3));
      m.q_guess = detail::requiredNumbers(*a, "q_guess", aw, -1);
      s.spec.arms.push_back(m);
    }
    out.push_back(s);
  });
  return out;
}

std::vector<ShippedMultiArm> loadShippedMultiArm() { return loadShippedMultiArm(systemsDirectory() + "/multi_arm.toml"); }

ShippedMultiArm findShippedMultiArm(const std::string& name) {
  return detail::findByName(loadShippedMultiArm(), name, "multi-arm system");
}

}  // namespace opspace
