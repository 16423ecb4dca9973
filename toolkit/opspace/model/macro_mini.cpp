#include <opspace/model/macro_mini.hpp>
#include <opspace/errors.hpp>

#include <Eigen/LU>
#include <stdexcept>

#include <opspace/model/detail/urdf_compose.hpp>

namespace opspace {

MacroMiniSystem composeMacroMini(const MacroMiniSpec& spec) {
  if (!spec.mount_xyz.allFinite() || !spec.mount_R.allFinite() ||
      !(spec.mount_R.transpose() * spec.mount_R).isIdentity(1e-9) || !(spec.mount_R.determinant() > 0))
    throw BadInput(spec.name + ": the mount transform must be a finite rigid transform");
  UrdfComposer composer(spec.name, "");
  MacroMiniSystem sys;
  composer.append(spec.macro_urdf_xml, MacroMiniSystem::kMacroPrefix, spec.macro_source);
  // The mount link must exist in the macro.
  const RobotModel macro = RobotModel::fromUrdfString(spec.macro_urdf_xml, spec.macro_source);
  if (!macro.hasLink(spec.mount_link))
    throw BadInput(spec.macro_source + ": no link '" + spec.mount_link + "' to mount the mini on");
  sys.mount_link = MacroMiniSystem::kMacroPrefix + spec.mount_link;
  sys.mini_root = composer.append(spec.mini_urdf_xml, MacroMiniSystem::kMiniPrefix, spec.mini_source);
  composer.fixedJoint("mini/mount", sys.mount_link, sys.mini_root, spec.mount_xyz, spec.mount_R);
  sys.urdf_xml = composer.str();
  return sys;
}

CoordinatePartition partitionCoordinates(const RobotModel& combined) {
  if (combined.nq() != combined.nv())
    throw BadInput(combined.name() + ": macro/mini partition needs nq == nv (one-coordinate joints)");
  CoordinatePartition p;
  const auto& names = combined.coordinateNames();
  const std::string macro = MacroMiniSystem::kMacroPrefix, mini = MacroMiniSystem::kMiniPrefix;
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].rfind(macro, 0) == 0) p.macro.push_back(static_cast<int>(i));
    else if (names[i].rfind(mini, 0) == 0) p.mini.push_back(static_cast<int>(i));
    else throw BadInput(combined.name() + ": coordinate '" + names[i] + "' is neither macro/ nor mini/");
  }
  if (p.macro.empty()) throw BadInput(combined.name() + ": the macro has no coordinates");
  if (p.mini.empty()) throw BadInput(combined.name() + ": the mini has no coordinates");
  return p;
}

std::string miniAloneUrdf(const MacroMiniSpec& spec, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& p_WB) {
  UrdfComposer composer(spec.name + "_mini_alone", "world");
  const std::string root = composer.append(spec.mini_urdf_xml, "", spec.mini_source);
  composer.fixedJoint("base_weld", "world", root, p_WB, R_WB);
  return composer.str();
}

}  // namespace opspace
