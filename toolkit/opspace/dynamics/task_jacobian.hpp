#pragma once
// Task kinematics of an operational point: the basic Jacobian J_o (eq. 5) with rows [v; w]
// in the task frame, and the bias J_o_dot * qdot.

#include <Eigen/Core>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_point.hpp>

namespace opspace {

struct TaskKinematics {
  Eigen::Vector3d p_BP = Eigen::Vector3d::Zero();       ///< the point, in the base frame
  Eigen::Matrix3d R_BL = Eigen::Matrix3d::Identity();   ///< the link's orientation in the base
  Eigen::MatrixXd J_o;       ///< 6 x n basic Jacobian, rows [v; w] in the task frame
  Eigen::VectorXd Jdot_qdot_o;  ///< 6-vector J_o_dot qdot, same rows
  Eigen::MatrixXd J;         ///< selected rows of J_o (m x n)
  Eigen::VectorXd Jdot_qdot; ///< selected rows of Jdot_qdot_o
};

/// Requires `state` realized to Stage::Velocity. Throws std::invalid_argument for an unknown
/// link. Cost: Simbody's frame Jacobian (O(n)) and its bias (O(n)).
void computeTaskKinematics(const RobotModel& model, const SimTK::State& state,
                           const OperationalPoint& point, TaskKinematics& out);

}  // namespace opspace
