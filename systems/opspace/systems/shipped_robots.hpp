#pragma once
// The registry of shipped robots (systems/robots.toml): name -> URDF, default operational
// point and nominal configuration.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace opspace {

struct ShippedRobot {
  std::string name;
  std::string urdf_path;  ///< absolute
  std::string tip;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::string task = "full";
  Eigen::VectorXd nominal_q;
};

/// Folder holding robots.toml and models/: $OPSPACE_SYSTEMS_DIR, else dataDirectory()/systems
/// (<opspace/io/data_directory.hpp>: installed beside the library, or the build tree's).
std::string systemsDirectory();

/// Parses robots.toml. Throws BadInput naming the file, the line, the table and the key
/// ("robots.toml:7: [panda] nominal_q: entry 3 is not a number"); an unknown key is an error.
std::vector<ShippedRobot> loadShippedRobots(const std::string& registry_path);
std::vector<ShippedRobot> loadShippedRobots();  ///< from systemsDirectory()/robots.toml

/// The shipped robot called `name`; throws std::invalid_argument listing the shipped names.
ShippedRobot findShippedRobot(const std::string& name);

/// A shipped name or a path to a URDF file; empty optional-like result when it is neither.
/// Returns the URDF path, or throws std::invalid_argument listing the shipped names.
std::string resolveRobot(const std::string& name_or_path);

}  // namespace opspace
