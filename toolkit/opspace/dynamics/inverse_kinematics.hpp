#pragma once
// Inverse kinematics of one operational point, for setting up scenarios (e.g. the start of a
// line that passes exactly through a singular pose): damped Newton on the task error
// e = [p_d - p; rotation-vector error] (the point's selected rows),
//   dq = J^T (J J^T + rho^2 I)^-1 e,
// with the step halved while it does not reduce |e|. The robot model is the system of record.

#include <Eigen/Core>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_point.hpp>

namespace opspace {

struct InverseKinematicsResult {
  Eigen::VectorXd q;
  double residual = 0;  ///< |e| at q (m and rad, selected rows)
  int iterations = 0;
};

/// Throws std::runtime_error naming the residual when |e| does not fall below `tolerance`
/// within `max_iterations` (an unreachable pose, or a guess too far away).
InverseKinematicsResult solveInverseKinematics(const RobotModel& model, const OperationalPoint& point,
                                               const Eigen::Vector3d& p_desired, const Eigen::Matrix3d& R_desired,
                                               const Eigen::VectorXd& q_guess, double tolerance = 1e-10,
                                               int max_iterations = 200, double damping = 1e-6);

}  // namespace opspace
