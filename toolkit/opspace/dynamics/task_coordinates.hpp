#pragma once
// Task quantities in operational coordinates x = [x_p; x_r] (paper §3.2, eqs. 4, 7, 8), from
// the basic model (J_o rows [v; w], Lambda_o, mu_o, p_o):
//   x_dot = E theta,  theta = J_o qdot               E = blockdiag(I, E_r)
//   J     = E J_o                                    eq. (4)
//   Jdot qdot = E_dot theta + E J_o_dot qdot
//   Lambda = E^+T Lambda_o E^+                       eq. (7)  (E^+ = E^-1 for minimal sets)
//   mu     = E^+T mu_o - Lambda E_dot theta
//   p      = E^+T p_o
//   F_o    = E^T F                                   eq. (8),   F = E^+T F_o
// so that Lambda xddot + mu + p = F (eq. 3) along the tangent space. For the non-minimal sets
// (direction cosines, Euler parameters) x_dot always lies in the tangent space range(E) of the
// constraint manifold and E^+ is the left inverse on it; a force component normal to it does
// no work and is absorbed by the constraint. Derivations: docs/orientation.md.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/dynamics/orientation_representation.hpp>

namespace opspace {

struct TaskCoordinates {
  std::string representation;       ///< OrientationRepresentation::name()
  std::vector<std::string> names;   ///< one per coordinate: "x", "y", "z", then e.g. "qw", ...
  Eigen::VectorXd x, xdot;
  Eigen::MatrixXd E_plus;           ///< m x m_x (always finite)
  double margin = 1.0;              ///< of the orientation block, see OrientationRepresentation
  bool representation_singular = false;
  // Empty at a representation singularity:
  std::optional<Eigen::MatrixXd> E, E_dot, J;
  std::optional<Eigen::VectorXd> Jdot_qdot;
  // Empty at a representation singularity or when the basic model is singular:
  std::optional<Eigen::MatrixXd> Lambda;
  std::optional<Eigen::VectorXd> mu, p;
};

/// The task's orientation rows wx, wy, wz must be present, consecutive and in that order (the
/// "full" and "orientation" tasks); any other rows are linear and keep E = 1. Positions are
/// those of the point in the task frame, the orientation is R_TL = R_BT^T R_BL. `reference`
/// (optional: a previous x of the same task, e.g. the last sample of a trajectory) selects
/// the continuous branch of x(R). Throws
/// std::invalid_argument for a task without its three rotation rows.
/// Index of wx in the task rows when wx, wy, wz are present, consecutive and in that order
/// (what computeTaskCoordinates needs); -1 otherwise.
int rotationBlock(const TaskSelection& task);

void computeTaskCoordinates(const OperationalSpaceModel& basic, const OperationalPoint& point,
                            const Eigen::VectorXd& qdot, const OrientationRepresentation& rep,
                            TaskCoordinates& out, const Eigen::VectorXd* reference = nullptr,
                            double singular_margin = OrientationRepresentation::kDefaultSingularMargin);

/// eq. (8): forces and moments F_o = E^T F from the generalized force F along x.
Eigen::VectorXd basicForceFromCoordinateForce(const Eigen::MatrixXd& E, const Eigen::VectorXd& F);
/// The inverse map on the tangent space: F = E^+T F_o (for minimal sets, E^-T F_o).
Eigen::VectorXd coordinateForceFromBasicForce(const Eigen::MatrixXd& E_plus, const Eigen::VectorXd& F_o);

}  // namespace opspace
