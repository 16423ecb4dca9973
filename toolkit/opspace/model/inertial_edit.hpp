#pragma once
// InertialEdit: a change of a robot's mass properties, applied in memory to a loaded model
// (RobotModel::withInertialEdit, Model::withInertialEdit) without touching the URDF text. What
// robustness studies and parameter sweeps need: a controller's deliberately wrong estimate
// (issue #5 scenario d), mass and mini-mass ratios (Theorem 2 studies), a payload.
//
// The coordinates, the joints and the links are unchanged, so an edited model can stand in for
// the real robot in a controller's estimates (OperationalSpaceController::setEstimateModel).
// A and g are linear in the inertial parameters: `scale = s` alone gives s A, s b and s g.

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace opspace {

struct InertialEdit {
  /// Every link's <mass> and <inertia> multiplied by this (> 0, finite).
  double scale = 1.0;
  /// Then each listed link's (its URDF name in the model) by its own factor, in list order; a
  /// link may be listed more than once. A link's mass is the one of its own <inertial>: a
  /// child welded to it by a fixed joint is another link.
  std::vector<std::pair<std::string, double>> link_scales;
  /// A point-like payload welded to a link: a solid sphere of radius 1 cm of `mass` kg (>= 0)
  /// centred at `p_L` in the link's frame, added to the link's body.
  struct PointMass {
    std::string link;
    double mass = 0.0;
    Eigen::Vector3d p_L = Eigen::Vector3d::Zero();
  };
  std::vector<PointMass> point_masses;

  /// True when the edit changes nothing (scale 1, no factor other than 1, no mass above 0).
  bool isIdentity() const;
};

/// The radius of the sphere a PointMass is modelled as (m).
constexpr double kPointMassRadius = 0.01;

}  // namespace opspace
