#pragma once
// Deliberately wrong models, for robustness studies (issue #5 scenario d): the same URDF with
// every link's mass and inertia scaled, and optionally an unmodelled (or a phantom) payload.
// The coordinates are unchanged, so a RobotModel built from the result can stand in for the
// real robot in a controller's estimates (OperationalSpaceController::setEstimateModel).

#include <Eigen/Core>
#include <string>

namespace opspace {

struct InertialPerturbation {
  double mass_scale = 1.0;          ///< every <mass> and <inertia> multiplied by this (> 0)
  std::string scaled_link;          ///< empty: mass_scale applies to every link; else to this one only
  std::string payload_link;         ///< empty: no payload
  double payload_mass = 0.0;        ///< kg, added as a point-like body fixed to payload_link
  Eigen::Vector3d payload_point = Eigen::Vector3d::Zero();  ///< in the payload link's frame
};

/// Returns the perturbed URDF text. Throws std::invalid_argument for malformed XML, a
/// non-positive scale, a negative payload, or an unknown payload or scaled link (naming `source`).
std::string perturbInertialParameters(const std::string& urdf_xml, const std::string& source,
                                      const InertialPerturbation& perturbation);

}  // namespace opspace
