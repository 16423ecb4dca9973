#pragma once
// Two copies of an arm rigidly holding one free object: a closed-chain Simbody system.
// The URDF has a `world` root; the arms' roots are welded to it at y = +separation/2 ("left/")
// and y = -separation/2 ("right/"), all their links and joints prefixed; the object is a box
// on a floating joint from `world`. Two loop welds (ModelOptions::loop_welds) glue each arm's
// tip link to a grasp frame on the object. The grasp frames are placed so that the chain is
// closed at the given arm configuration, with the object's y axis along the line between the
// two tips, its z axis as close to world z as possible, and its centre `height`/2 below the
// tips' midpoint.

#include <Eigen/Core>
#include <string>

#include <opspace/model/robot_model.hpp>

namespace opspace {

struct DualArmSpec {
  std::string arm_urdf;          ///< path of the arm's URDF
  std::string tip_link;          ///< the link that grasps the object
  Eigen::VectorXd q_arm;         ///< both arms start here (independent coordinates of one arm)
  double separation = 0.8;       ///< distance between the arms' bases along world y (m)
  double object_mass = 2.0;      ///< kg
  double object_height = 0.05;   ///< box height (m); the box spans the tips in y, 0.1 m in x
};

struct DualArmSystem {
  std::string urdf_xml;          ///< the merged URDF (no loop closures: those are below)
  ModelOptions options;          ///< loop_welds set; gravity etc. may be changed before loading
  Eigen::VectorXd q0;            ///< [q_left; q_right; object qw qx qy qz x y z]: chain closed
  std::string object_link = "object";
  std::string left_tip, right_tip;
};

/// Throws std::invalid_argument (bad spec) or ModelError (the arm URDF).
DualArmSystem makeDualArm(const DualArmSpec& spec);

}  // namespace opspace
