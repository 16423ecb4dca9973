#pragma once
// The augmented-object controller (paper section 7, eqs. 37-39) for a multi-arm closed chain
// composed by toolkit/model/multi_arm:
//   F*  = a_d + kv (v_d - xdot) + kp e          (e = [p_d - p; rotation-vector error], task rows)
//   F_+ = Lambda_+ F* + mu_+ + p_+              (eq. 38, from computeAugmentedObjectModel)
//   F_i = distribution of F_+ (eq. 37): minimum total effort with the commanded tensions as
//         constraints, or the naive equal split F_+/N with the tensions then set; the tension
//         pairs sum to zero, so they change the motion not at all (test_control). Arm i spends
//         Lambda_i F* + mu_i + p_i of F_i on its own dynamics and transmits the rest to the
//         object, so the tensions are constrained on F_i - (Lambda_i F* + mu_i + p_i);
//   internal-force regulation: the tensions the arms transmit are read every tick from the
//         measured grasp wrenches (ControllerContext::wrench: each arm's wrench at P in task rows,
//         stacked, as wrist sensors or joint-torque sensing give them under the torques held
//         since the last tick; in simulation graspWrenchSensor() of toolkit/sim supplies them
//         from measuredGraspWrenches) through the virtual linkage
//         (VirtualLinkage::tensions), and an integral term corrects the commanded tensions:
//         t_c = t_d + I,  I += tension_ki T (t_d - t_measured). With a perfect model the
//         feed-forward alone transmits t_d exactly; with a wrong estimate it does not, and the
//         integral removes the error (test_control, docs/multi_arm.md);
//   Gamma_i = J_i^T F_i + N_i^T (-A_i kd_null qdot_i) on arm i's joints (the second term damps
//         a redundant arm's self-motion in its dynamically consistent null space at P, which
//         the object does not feel); the object's free joint gets nothing.
// With a perfect model the object at its operational point behaves as the unit mass of eq. 39,
// e'' + kv e' + kp e = 0, up to the sampling.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include <opspace/control/force_distribution.hpp>
#include <opspace/control/operational_space_controller.hpp>
#include <opspace/model/multi_arm.hpp>
#include <opspace/dynamics/augmented_object_model.hpp>
#include <opspace/control/controller.hpp>

namespace opspace {

enum class ForceSplit { MinimumEffort, EqualSplit };
const char* toString(ForceSplit s);
ForceSplit parseForceSplit(const std::string& text);  ///< "minimum-effort" | "equal"; throws std::invalid_argument

struct AugmentedObjectGains {
  double kp = 100.0, kv = 20.0;
  double kd_null = 10.0;              ///< self-motion damping of redundant arms (1/s)
  double tension_ki = 50.0;           ///< integral gain (1/s) on the transmitted-tension error; 0: feed-forward only
  ForceSplit split = ForceSplit::MinimumEffort;
  std::vector<SqueezePair> squeeze;   ///< commanded tensions between grasp pairs (N)
  void validate(size_t arms) const;   ///< throws std::invalid_argument naming the field
};

class AugmentedObjectController final : public Controller {
 public:
  AugmentedObjectController(MultiArmSpec spec, MultiArmSystem system, TaskSelection task, TaskTrajectory trajectory,
                            AugmentedObjectGains gains);
  ~AugmentedObjectController() override;
  std::string name() const override { return "augmented-object"; }
  /// With squeeze pairs, ctx.wrench must hold the measured grasp wrenches (arms x task rows,
  /// stacked; BadInput otherwise).
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override;
  /// Forgets the tension integral and the first-reading flag, and the diagnostics.
  void reset() override;

  /// The controller's estimates: a model with the same coordinates (e.g. the composed URDF
  /// with its inertias edited, RobotModel::withInertialEdit) for the arms' terms, and the
  /// object's mass (and so its inertia) as a multiple of the real one. The grasp-wrench reading
  /// stays on the real model: it stands for a sensor.
  void setEstimate(std::shared_ptr<const RobotModel> model, double object_mass_scale);

  /// |e|, the commanded tension of the first squeeze pair (0 without one), the total effort
  /// sum |Gamma_i|^2, x_d (3), and the tension of the first pair as transmitted at this tick
  /// (under the previous tick's torques; 0 without a pair).
  std::vector<std::string> diagnosticNames() const override;
  Eigen::VectorXd diagnostics() const override;

  /// The wrenches the arms actually apply to the object at P (task rows), at a state realized
  /// to Stage::Acceleration: from each arm's own equations of motion with the accelerations of
  /// the constrained solution, J_i^T F_i = Gamma_i - A_i qddot_i - b_i - g_i (least squares for
  /// a redundant arm), the way joint-torque sensing would estimate them.
  std::vector<Eigen::VectorXd> measuredGraspWrenches(const RobotModel& model, const SimTK::State& state) const;
  /// The same, stacked as ControllerContext::wrench expects them.
  Eigen::VectorXd measuredGraspWrenchVector(const RobotModel& model, const SimTK::State& state) const;

 private:
  std::vector<Eigen::VectorXd> graspWrenches(const RobotModel& model, const SimTK::State& state, const AugmentedObjectModel& m) const;

  MultiArmSpec spec_;
  MultiArmSystem system_;
  TaskSelection task_;
  TaskTrajectory trajectory_;
  AugmentedObjectGains gains_;
  MultiArmSpec estimate_spec_;                    ///< spec_ with the estimated object
  std::shared_ptr<const RobotModel> estimate_model_;
  struct StateCache;
  std::unique_ptr<StateCache> state_;             ///< a Simbody state set from the measured q, qdot
  Eigen::VectorXd integral_;                      ///< per commanded pair (N)
  bool measured_once_ = false;
  double e_norm_ = 0, tension_cmd_ = 0, tension_measured_ = 0, effort_ = 0;
  Eigen::Vector3d x_desired_ = Eigen::Vector3d::Zero();
};

}  // namespace opspace
