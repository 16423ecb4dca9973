#include <opspace/systems/shipped_models.hpp>

#include <opspace/errors.hpp>
#include <opspace/model/macro_mini.hpp>
#include <opspace/model/multi_arm.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace {

std::vector<std::string> shippedModelNames() {
  std::vector<std::string> names;
  for (const auto& r : loadShippedRobots()) names.push_back(r.name);
  for (const auto& s : loadShippedMacroMini()) names.push_back(s.name);
  for (const auto& s : loadShippedMultiArm()) names.push_back(s.name);
  return names;
}

Model shippedModel(const std::string& name, ModelRoute route) {
  for (const auto& r : loadShippedRobots()) {
    if (r.name != name) continue;
    OperationalPoint p;
    p.link = r.tip;
    p.p_L = r.point;
    p.task = TaskSelection::parse(r.task);
    return Model::fromUrdfFile(r.urdf_path, {p}, {}, route);
  }
  for (const auto& s : loadShippedMacroMini()) {
    if (s.name != name) continue;
    return Model::fromUrdfString(composeMacroMini(s.spec).urdf_xml, "macro-mini(" + name + ")", {s.operationalPoint()},
                                 {}, route);
  }
  for (const auto& s : loadShippedMultiArm()) {
    if (s.name != name) continue;
    const MultiArmSystem sys = composeMultiArm(s.spec);
    ModelOptions options = sys.options;
    options.gravity = s.gravity;
    OperationalPoint p;
    p.link = sys.object_link;
    p.p_L = s.spec.object.point;
    p.task = s.task;
    return Model::fromUrdfString(sys.urdf_xml, "multi-arm(" + name + ")", {p}, options, route);
  }
  std::string list;
  for (const auto& n : shippedModelNames()) list += (list.empty() ? "" : ", ") + n;
  throw BadInput("'" + name + "' is not a shipped robot or system (" + list + ")");
}

}  // namespace opspace
