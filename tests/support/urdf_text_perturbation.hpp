#pragma once
// The text route of an inertial edit, for the tests only: the URDF with every link's mass and
// inertia scaled (or one link's), and optionally a payload as a new link welded to another. The
// library edits a loaded model in memory (RobotModel::withInertialEdit); this rewrite of the XML
// followed by a fresh parse is the independent route it is checked against.

#include <Eigen/Core>
#include <string>

namespace opspace::test {

struct InertialPerturbation {
  double mass_scale = 1.0;          ///< every <mass> and <inertia> multiplied by this (> 0)
  std::string scaled_link;          ///< empty: mass_scale applies to every link; else to this one only
  std::string payload_link;         ///< empty: no payload
  double payload_mass = 0.0;        ///< kg, added as a point-like body fixed to payload_link
  Eigen::Vector3d payload_point = Eigen::Vector3d::Zero();  ///< in the payload link's frame
};

/// Returns the perturbed URDF text. Throws std::invalid_argument for malformed XML, a
/// non-positive scale, a negative payload, or an unknown payload or scaled link (naming `source`).
std::string rewriteInertialParameters(const std::string& urdf_xml, const std::string& source,
                                     const InertialPerturbation& perturbation);

}  // namespace opspace::test
