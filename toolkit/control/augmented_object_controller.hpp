#pragma once
// The augmented-object controller (paper section 7, eqs. 37-39) for a multi-arm closed chain
// composed by toolkit/model/multi_arm:
//   F*  = a_d + kv (v_d - xdot) + kp e          (e = [p_d - p; rotation-vector error], task rows)
//   F_+ = Lambda_+ F* + mu_+ + p_+              (eq. 38, from computeAugmentedObjectModel)
//   F_i = distribution of F_+ (eq. 37): minimum total effort, or the naive equal split F_+/N,
//         plus the internal squeeze wrenches of the commanded tensions (virtual linkage): they
//         sum to zero, so they change the forces the arms transmit to the object by exactly
//         that pair and the motion not at all (test_control). Closed-loop regulation of the
//         transmitted internal force is not implemented yet (issue #8).
//   Gamma_i = J_i^T F_i + N_i^T (-A_i kd_null qdot_i) on arm i's joints (the second term damps
//         a redundant arm's self-motion in its dynamically consistent null space at P, which
//         the object does not feel); the object's free joint gets nothing.
// With a perfect model the object at its operational point behaves as the unit mass of eq. 39,
// e'' + kv e' + kp e = 0, up to the sampling.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "control/force_distribution.hpp"
#include "control/operational_space_controller.hpp"
#include "model/multi_arm.hpp"
#include "sim/controller.hpp"

namespace opspace {

enum class ForceSplit { MinimumEffort, EqualSplit };
const char* toString(ForceSplit s);
ForceSplit parseForceSplit(const std::string& text);  ///< "minimum-effort" | "equal"; throws std::invalid_argument

struct AugmentedObjectGains {
  double kp = 100.0, kv = 20.0;
  double kd_null = 10.0;              ///< self-motion damping of redundant arms (1/s)
  ForceSplit split = ForceSplit::MinimumEffort;
  std::vector<SqueezePair> squeeze;   ///< commanded tensions between grasp pairs (N)
  void validate(size_t arms) const;   ///< throws std::invalid_argument naming the field
};

class AugmentedObjectController final : public Controller {
 public:
  AugmentedObjectController(MultiArmSpec spec, MultiArmSystem system, TaskSelection task, TaskTrajectory trajectory,
                            AugmentedObjectGains gains);
  std::string name() const override { return "augmented-object"; }
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override;

  /// |e|, the commanded tension of the first squeeze pair (0 without one), the total effort
  /// sum |Gamma_i|^2, and x_d (3).
  std::vector<std::string> diagnosticNames() const override;
  Eigen::VectorXd diagnostics() const override;

  /// The wrenches the arms actually apply to the object at P (task rows), at a state realized
  /// to Stage::Acceleration: from each arm's own equations of motion with the accelerations of
  /// the constrained solution, J_i^T F_i = Gamma_i - A_i qddot_i - b_i - g_i (least squares for
  /// a redundant arm), the way joint-torque sensing would estimate them.
  std::vector<Eigen::VectorXd> measuredGraspWrenches(const RobotModel& model, const SimTK::State& state) const;

 private:
  MultiArmSpec spec_;
  MultiArmSystem system_;
  TaskSelection task_;
  TaskTrajectory trajectory_;
  AugmentedObjectGains gains_;
  double e_norm_ = 0, tension_cmd_ = 0, effort_ = 0;
  Eigen::Vector3d x_desired_ = Eigen::Vector3d::Zero();
};

}  // namespace opspace
