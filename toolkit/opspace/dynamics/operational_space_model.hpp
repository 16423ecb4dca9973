#pragma once
// The operational-space model of one operational point at one state (paper §3, §5):
//   Lambda^-1 = J A^-1 J^T                      eq. (17)
//   Lambda    = (J A^-1 J^T)^-1                  (symmetric factorization, rank-checked)
//   Jbar      = A^-1 J^T Lambda                  eq. (21)
//   N^T       = I - J^T Jbar^T                   eq. (26)
//   mu        = Jbar^T b - Lambda Jdot qdot      eq. (23)
//   p         = Jbar^T g                         eq. (24)
// so that Lambda xddot + mu + p = F  (eq. 22) under Gamma = J^T F.

#include <Eigen/Core>
#include <opspace/dynamics/regularized_inverse.hpp>
#include <opspace/errors.hpp>
#include <optional>

#include <opspace/errors.hpp>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/dynamics/operational_point.hpp>
#include <opspace/dynamics/task_jacobian.hpp>

namespace opspace {

struct OperationalSpaceOptions {
  /// An eigenvalue l of Lambda^-1 counts as zero when l <= relative_tolerance * l_max.
  double relative_tolerance = 1e-8;
  /// How Lambda is formed where Lambda^-1 is rank deficient (regularized_inverse.hpp): exact
  /// (the default: flag `singular`, leave Lambda, Jbar, N^T, mu, p empty, JSON null), truncate
  /// (the pseudo-inverse on the regular eigenspace) or damp (rho = parameter * l_max).
  RegularizedInverse inverse = RegularizedInverse::exact();
};

struct OperationalSpaceModel {
  JointSpaceDynamics joint;  ///< A, b, g
  TaskKinematics task;       ///< J_o, J, Jdot qdot, point position
  Eigen::MatrixXd Lambda_inv;
  Eigen::VectorXd Lambda_inv_eigenvalues;  ///< ascending
  int rank = 0;                            ///< numerical rank of Lambda^-1
  bool singular = false;
  double det_JJT = 0.0;
  double cond_Lambda_inv = 0.0;            ///< l_max / l_min; +inf when l_min <= 0
  std::optional<Eigen::MatrixXd> Lambda;
  std::optional<Eigen::VectorXd> Lambda_eigenvalues;  ///< ascending
  std::optional<Eigen::MatrixXd> Jbar;
  std::optional<Eigen::MatrixXd> N_T;
  std::optional<Eigen::VectorXd> mu;
  std::optional<Eigen::VectorXd> p;
};


/// Requires `state` realized to Stage::Velocity. Never produces NaN: near a singularity it
/// follows `options.inverse`.
void computeOperationalSpaceModel(const RobotModel& model, const SimTK::State& state,
                                  const OperationalPoint& point,
                                  const OperationalSpaceOptions& options,
                                  OperationalSpaceModel& out);

/// The part of computeOperationalSpaceModel after A, b, g and the task kinematics: from
/// out.joint and out.task, Lambda^-1, its eigen-based rank test, Lambda under `options`' policy,
/// Jbar, N^T, mu and p. Shared by the Simbody route and the kernel's report
/// (operational_space_kernel.hpp). Throws Singular naming `model_name`.
void completeOperationalSpaceModel(const std::string& model_name, const OperationalSpaceOptions& options,
                                   OperationalSpaceModel& out);

/// The report of a route that has already factored A and Lambda^-1 (the kernel): from
/// out.joint, out.task and out.Lambda_inv, and the regular-case Lambda, Jbar, N^T, mu and p that
/// route computed with its own factors. One eigendecomposition of Lambda^-1 (values only) for
/// the rank test; Lambda's eigenvalues are their reciprocals. No second factorisation: only
/// when the rank test finds Lambda^-1 singular does it run completeOperationalSpaceModel's
/// policy path.
void reportFactoredOperationalSpaceModel(const std::string& model_name, const OperationalSpaceOptions& options,
                                         const Eigen::Ref<const Eigen::MatrixXd>& Lambda,
                                         const Eigen::Ref<const Eigen::MatrixXd>& Jbar,
                                         const Eigen::Ref<const Eigen::MatrixXd>& N_T,
                                         const Eigen::Ref<const Eigen::VectorXd>& mu,
                                         const Eigen::Ref<const Eigen::VectorXd>& p, OperationalSpaceModel& out);

}  // namespace opspace
