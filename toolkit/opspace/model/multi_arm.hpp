#pragma once
// Multi-arm closed chains (paper section 7): N arms, each on its own base pose, rigidly holding
// one object, built as one Simbody system: the arms' links (prefixed "arm<k>/") and a box
// "object" on a free joint (floating, or planar for planar systems) from a `world` root; each
// grasp is a loop weld (SimTK::Constraint::Weld) between the arm's tip frame and a grasp frame
// on the object. The system assembles from a desired object pose with Simbody's Assembler.

#include <Eigen/Core>
#include <string>
#include <vector>

#include <opspace/model/robot_model.hpp>

namespace opspace {

struct ArmMount {
  std::string urdf_xml, source;  ///< the arm's URDF text, and its name in messages
  std::string tip_link;          ///< the arm's own link name
  Eigen::Matrix3d R_base = Eigen::Matrix3d::Identity();   ///< arm base in the world
  Eigen::Vector3d p_base = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_grasp = Eigen::Matrix3d::Identity();  ///< the tip frame in the object frame
  Eigen::Vector3d p_grasp = Eigen::Vector3d::Zero();
  Eigen::VectorXd q_guess;       ///< assembly guess (the arm's own coordinates)
};

struct HeldObject {
  double mass = 1.0;
  Eigen::Vector3d size = Eigen::Vector3d(0.2, 0.3, 0.1);  ///< uniform box, centred on its frame
  Eigen::Vector3d point = Eigen::Vector3d::Zero();        ///< the operational point, object frame
  bool planar = false;  ///< a planar joint (x, y, rotation about z) instead of a floating one
};

struct MultiArmSpec {
  std::string name = "multi_arm";
  std::vector<ArmMount> arms;
  HeldObject object;
};

struct MultiArmSystem {
  std::string urdf_xml;                 ///< arms, world, object; the grasps are in options
  ModelOptions options;                 ///< loop_welds set (gravity etc. may be changed)
  std::vector<std::string> prefixes;    ///< "arm1/", "arm2/", ...
  std::vector<std::string> tip_links;   ///< prefixed
  std::string object_link = "object";
};

/// Throws std::invalid_argument naming the arm for bad specs (fewer than two arms, a
/// non-positive mass or size, an unknown tip link, a grasp that is not a rotation).
MultiArmSystem composeMultiArm(const MultiArmSpec& spec);

/// The coordinates of arm k (0-based) in a model loaded from a composed system, in model order.
std::vector<int> armCoordinates(const RobotModel& model, const MultiArmSystem& sys, size_t k);

/// The closed chain with the object at (R_WO, p_WO): the arms' coordinates are moved from
/// their guesses onto the constraint manifold by Simbody's Assembler with the object locked.
/// Returns the independent q. Throws std::runtime_error naming the worst grasp and its weld
/// error when the grasps cannot be reached within `tolerance`.
Eigen::VectorXd assembleMultiArm(const RobotModel& model, const MultiArmSystem& sys, const MultiArmSpec& spec,
                                 const Eigen::Matrix3d& R_WO, const Eigen::Vector3d& p_WO, double tolerance = 1e-10);

/// Arm k alone on its base pose (its links keep their own names), for the per-arm quantities.
std::string armAloneUrdf(const MultiArmSpec& spec, size_t k);

}  // namespace opspace
