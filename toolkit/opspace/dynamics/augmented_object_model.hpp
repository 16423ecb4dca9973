#pragma once
// The augmented object's operational-space model by addition (paper section 7, eqs. 33-36), for
// a multi-arm closed chain composed by toolkit/model/multi_arm, from the tree dynamics of the
// composed model (A, b, g are block diagonal over the arms and the object: the grasps are loop
// constraints, not tree joints):
//   Lambda_i = (J_i A_i^-1 J_i^T)^-1, mu_i = Lambda_i (J_i A_i^-1 b_i - Jdot_i qdot_i),
//   p_i = Lambda_i J_i A_i^-1 g_i, with J_i arm i's Jacobian at the object's operational point P
//   (through its grasp), and the object's own terms in closed form (rigidObjectTerms).
// analysis/augmented_object checks it against Simbody's constrained dynamics.

#include <Eigen/Core>
#include <vector>

#include <opspace/model/multi_arm.hpp>
#include <opspace/dynamics/operational_point.hpp>

namespace opspace {

struct OperationalTerms {
  Eigen::MatrixXd Lambda;
  Eigen::VectorXd mu, p;
};

/// A uniform box (HeldObject) at orientation R (its frame in the base) with angular velocity w,
/// seen at its operational point: Lambda_L = [M I, -M [r]x; M [r]x, I_c - M [r]x^2],
/// mu_L = [M w x (w x r); w x I_c w + M r x (w x (w x r))], p_L = [-M g; r x (-M g)], with r from
/// the point to the centre; the task rows only.
OperationalTerms rigidObjectTerms(const HeldObject& object, const Eigen::Matrix3d& R, const Eigen::Vector3d& w,
                                  const Eigen::Vector3d& gravity, const TaskSelection& task);

struct AugmentedObjectModel {
  OperationalTerms total;                 ///< Lambda_+, mu_+, p_+
  OperationalTerms object;
  std::vector<OperationalTerms> arms;
  std::vector<Eigen::MatrixXd> J;         ///< each arm's Jacobian at P (task rows x its coordinates)
  std::vector<Eigen::MatrixXd> A;         ///< each arm's block of the tree's A
  std::vector<std::vector<int>> coordinates;
  std::vector<Eigen::Vector3d> grasp_points;  ///< each tip frame's origin, base frame
  Eigen::Vector3d p_P;                    ///< P, base frame
  Eigen::Matrix3d R_O;                    ///< the object's orientation
  Eigen::VectorXd xdot;                   ///< the velocity of P (task rows of [v; w])
  bool singular_arm = false;              ///< some arm's J_i A_i^-1 J_i^T is rank deficient
};

/// At a state of the composed model (realized to Stage::Velocity). Throws
/// std::invalid_argument when the model does not match the system.
AugmentedObjectModel computeAugmentedObjectModel(const RobotModel& model, const SimTK::State& state,
                                                 const MultiArmSpec& spec, const MultiArmSystem& sys,
                                                 const TaskSelection& task);

}  // namespace opspace
