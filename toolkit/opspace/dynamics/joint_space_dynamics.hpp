#pragma once
// Joint-space dynamics, eq. (1):  A(q) qddot + b(q, qdot) + g(q) = Gamma.
// Expressed in the model's independent coordinates (mimic joints eliminated through the
// constant speed map S: A = S^T M S, b = S^T c, g = S^T g_full).

#include <Eigen/Core>

#include <opspace/model/robot_model.hpp>

namespace opspace {

struct JointSpaceDynamics {
  Eigen::MatrixXd A;  ///< kinetic energy (mass) matrix, n x n, symmetric positive definite
  Eigen::VectorXd b;  ///< centrifugal and Coriolis joint forces (incl. gyroscopic terms)
  Eigen::VectorXd g;  ///< gravity joint forces: the torque that holds the arm still
};

/// Requires `state` realized to Stage::Velocity (RobotModel::setState does that).
/// Cost: Simbody's O(n^2) calcM plus two O(n) passes.
void computeJointSpaceDynamics(const RobotModel& model, const SimTK::State& state,
                               JointSpaceDynamics& out);

/// Gravity joint forces alone (needs Stage::Position).
Eigen::VectorXd computeGravityForces(const RobotModel& model, const SimTK::State& state);

}  // namespace opspace
