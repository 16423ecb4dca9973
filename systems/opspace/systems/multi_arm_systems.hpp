#pragma once
// The registry of shipped multi-arm closed chains (systems/multi_arm.toml).

#include <Eigen/Core>
#include <string>
#include <vector>

#include <opspace/model/multi_arm.hpp>
#include <opspace/dynamics/operational_point.hpp>

namespace opspace {

struct ShippedMultiArm {
  std::string name, description;
  MultiArmSpec spec;
  TaskSelection task;
  Eigen::Matrix3d R_WO = Eigen::Matrix3d::Identity();  ///< nominal object pose
  Eigen::Vector3d p_WO = Eigen::Vector3d::Zero();
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< planar systems: in their plane (a vertical plane)
};

/// Throws BadInput naming the file, the line, the table and the key (an unknown key is an
/// error).
std::vector<ShippedMultiArm> loadShippedMultiArm(const std::string& registry_path);
std::vector<ShippedMultiArm> loadShippedMultiArm();  ///< systemsDirectory()/multi_arm.toml
/// Throws std::invalid_argument listing the shipped names.
ShippedMultiArm findShippedMultiArm(const std::string& name);

}  // namespace opspace
