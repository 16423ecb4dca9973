#pragma once
// Theorem 3 (paper section 7, eqs. 33-36), the augmented object, verified against Simbody's
// own constrained dynamics of the closed chain.
//   additive route:   Lambda_+ = Lambda_L + sum_i Lambda_i,  mu_+ = mu_L + sum_i mu_i,
//                     p_+ = p_L + sum_i p_i, with Lambda_i, mu_i, p_i arm i's operational-space
//                     model at the object's operational point (through its grasp), computed on
//                     arm i alone (toolkit/opspace), and the object's own terms in closed form;
//   constrained route: the closed chain (arms + free object + grasp welds, zero joint torques)
//                     in Simbody: a unit wrench at the operational point gives a column of
//                     Lambda_+^-1 (no gravity, at rest); with velocities and no wrench,
//                     xddot = -Lambda_+^-1 mu_+; with gravity at rest, xddot = -Lambda_+^-1 p_+.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <vector>

#include <opspace/model/multi_arm.hpp>
#include <opspace/dynamics/augmented_object_model.hpp>
#include <opspace/dynamics/operational_point.hpp>
#include <opspace/dynamics/operational_space_model.hpp>

namespace opspace {

struct AugmentedObjectTerms {
  Eigen::MatrixXd Lambda;
  Eigen::VectorXd mu, p;
};

struct AugmentedObjectReport {
  AugmentedObjectTerms additive, constrained;      ///< the two routes
  AugmentedObjectTerms object;                     ///< Lambda_L, mu_L, p_L
  std::vector<AugmentedObjectTerms> arms;          ///< Lambda_i, mu_i, p_i
  double lambda_error = 0, mu_error = 0, p_error = 0;  ///< relative max-norm differences
  double cond_Lambda = 0;                          ///< of the constrained Lambda_+
  Eigen::VectorXd qdot;                            ///< the velocity used: qdot projected onto the constraints
  double constraint_error = 0;                     ///< weld position error of the state
  bool singular_arm = false;                       ///< some arm's Lambda_i^-1 is rank deficient there
};

/// The parts of the additive route. Empty functions mean the library's own (rigidObjectTerms;
/// computeOperationalSpaceModel on the arm alone); the paper claims pass theirs, and their
/// mutation tests pass wrong ones (studies/opspace/studies/paper).
struct AdditiveRoute {
  std::function<OperationalTerms(const HeldObject& object, const Eigen::Matrix3d& R, const Eigen::Vector3d& w,
                                 const Eigen::Vector3d& gravity, const TaskSelection& task)>
      object_terms;
  /// Arm k alone at (q, qdot) with `point` at the object's operational point through its grasp.
  /// A singular result (no Lambda) is recomputed by the library with the truncated inverse and
  /// the report says singular_arm.
  std::function<OperationalSpaceModel(const RobotModel& arm, const OperationalPoint& point, const Eigen::VectorXd& q,
                                      const Eigen::VectorXd& qdot)>
      arm_model;
};

class AugmentedObjectAnalysis {
 public:
  /// Loads the closed chain with and without gravity, and each arm alone. `task`: the rows of
  /// [v; w] at the object's operational point (planar systems: TaskSelection::planar()).
  AugmentedObjectAnalysis(const MultiArmSpec& spec, const TaskSelection& task,
                          const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));
  ~AugmentedObjectAnalysis();

  const RobotModel& model() const;  ///< the closed chain (with gravity)
  const MultiArmSystem& system() const;
  OperationalPoint objectPoint() const;

  /// Both routes at a closed-chain state (q from assembleMultiArm; qdot is projected onto the
  /// velocity constraints first). Throws std::invalid_argument for sizes.
  AugmentedObjectReport at(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, const AdditiveRoute& route = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace opspace
