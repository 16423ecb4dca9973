#pragma once
// Macro/mini composition (paper section 6): a mini-manipulator mounted on a link of a
// macro-manipulator, as one URDF and so one Simbody system, with the coordinates of each part
// recorded. The mini alone, its base welded at the mount frame's current pose, is available
// for comparison (Theorem 2).

#include <Eigen/Core>
#include <string>
#include <vector>

#include <opspace/model/robot_model.hpp>

namespace opspace {

struct MacroMiniSpec {
  std::string name = "macro_mini";
  std::string macro_urdf_xml, macro_source;  ///< URDF text and its name in messages
  std::string mini_urdf_xml, mini_source;
  std::string mount_link;                    ///< macro link carrying the mini (macro's own name)
  Eigen::Vector3d mount_xyz = Eigen::Vector3d::Zero();          ///< mini base in the mount link
  Eigen::Matrix3d mount_R = Eigen::Matrix3d::Identity();
};

struct MacroMiniSystem {
  std::string urdf_xml;                      ///< the composed URDF (links "macro/...", "mini/...")
  static constexpr const char* kMacroPrefix = "macro/";
  static constexpr const char* kMiniPrefix = "mini/";
  std::string mount_link;                    ///< prefixed
  std::string mini_root;                     ///< prefixed root link of the mini
};

/// One description of a mini already mounted on its macro, split at a joint: the mini is the
/// subtree below `mini_first_joint` (that joint its first), the macro everything else. The
/// mini's root is a new massless link "mount" (or "mount_1", ... if taken), at the joint's
/// parent link (the mount link, identity mount transform), so that composing the two parts
/// gives back the same multibody system. Only <link> and <joint> elements are kept. Throws
/// BadInput naming `source`: unreadable XML, no such joint (the joints are listed), a fixed
/// joint, or a <mimic> whose joints lie on the two sides of the split.
MacroMiniSpec splitMacroMini(const std::string& urdf_xml, const std::string& mini_first_joint, const std::string& source);

/// Throws std::invalid_argument naming the source for unreadable URDF text or an unknown mount
/// link.
MacroMiniSystem composeMacroMini(const MacroMiniSpec& spec);

/// Indices (into q and qdot, which coincide for these 1-DOF joints) of the macro's and the
/// mini's coordinates in a model loaded from a composed URDF, in model order. Throws
/// std::invalid_argument when a part has no coordinates, or for joints with nq != nv.
struct CoordinatePartition {
  std::vector<int> macro, mini;
};
CoordinatePartition partitionCoordinates(const RobotModel& combined);

/// The mini alone: its root welded to a `world` root at the pose (R_WB, p_WB), e.g. the mount
/// frame of the combined system at some configuration. Its links keep their own names.
std::string miniAloneUrdf(const MacroMiniSpec& spec, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& p_WB);

}  // namespace opspace
