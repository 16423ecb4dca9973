#pragma once
// Sampled controllers (paper §4's two-rate scheme). A controller has a fast servo layer that
// runs every `servo_period` seconds and writes the joint torques Gamma, held constant (zero-
// order hold) until its next tick, and optionally a slow layer that runs every
// `parameter_period` seconds to update the dynamic parameters (Lambda, mu, p, Jbar, N^T) the
// servo uses. At a time where both tick, the slow layer runs first.
//
// A controller is given what a real robot gives: the time, the measured q and qdot, and a
// measured wrench. It never sees a simulator's state, so the same object runs on hardware or in
// toolkit/sim (which adapts it: it stops the integrator at every tick, so the right-hand side
// is smooth between ticks, and fills the context from its state and its sensors).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <opspace/model/robot_model.hpp>

namespace opspace {

/// What a controller is given at a tick.
struct ControllerContext {
  const RobotModel& model;     ///< the robot's description (coordinates, limits, dynamics)
  double t;                    ///< s
  Eigen::VectorXd q, qdot;     ///< measured independent coordinates and speeds
  /// The latest measured wrench(es), empty if none: a force/torque sensor's filtered [f; m] in
  /// its frame, or, for AugmentedObjectController, the grasp wrenches [f; m] of every arm, stacked.
  Eigen::VectorXd wrench;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;

  /// Slow layer (optional): update the dynamic parameters.
  virtual void updateParameters(const ControllerContext& /*ctx*/) {}
  /// Fast layer: the torques to hold until the next servo tick (size model.nv()).
  virtual void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) = 0;
  /// Forgets what earlier ticks left behind (integrators, the posture taken at the first tick,
  /// cached parameters), so that the next tick starts as the first did. Every such state of a
  /// controller is listed at its reset().
  virtual void reset() {}

  /// Optional named values the controller computed at its last tick (task errors, ...); the
  /// trajectory recorder writes them as ctrl_<name> columns.
  virtual std::vector<std::string> diagnosticNames() const { return {}; }
  virtual Eigen::VectorXd diagnostics() const { return {}; }

  double servoPeriod() const { return servo_period_; }
  double parameterPeriod() const { return parameter_period_; }  ///< 0: no slow layer
  /// Throws std::invalid_argument unless 0 < servo; 0 <= parameter (0 = none).
  void setRates(double servo_period, double parameter_period = 0.0);

 private:
  double servo_period_ = 1e-3;
  double parameter_period_ = 0.0;
};

/// Gamma = 0: passive motion.
class ZeroTorqueController final : public Controller {
 public:
  std::string name() const override { return "none"; }
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override;
};

/// Joint-space PD with gravity compensation on the actuated joints:
///   Gamma_j = Kp_j (q_d,j - q_j) - Kd_j qdot_j + g_j(q)   for each actuated joint j, 0 elsewhere,
/// with g from toolkit/opspace/dynamics/joint_space_dynamics (eq. 1's gravity torque) at the
/// measured q. By default every
/// one-coordinate joint (revolute, continuous, prismatic) is actuated; floating and planar
/// joints (e.g. a held object) are not.
class JointPdController final : public Controller {
 public:
  /// q_desired, kp, kd: one entry per actuated joint, in model order.
  JointPdController(const RobotModel& model, Eigen::VectorXd q_desired, Eigen::VectorXd kp, Eigen::VectorXd kd,
                    bool gravity_compensation);
  std::string name() const override { return "joint-pd"; }
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override;
  /// The actuated joints' (coordinate index, speed index), in model order.
  static std::vector<std::pair<int, int>> actuatedJoints(const RobotModel& model);
  ~JointPdController() override;

 private:
  struct StateCache;
  std::unique_ptr<StateCache> state_;  ///< a Simbody state of the model, set from q at each tick
  std::vector<std::pair<int, int>> joints_;
  Eigen::VectorXd q_desired_, kp_, kd_;
  bool gravity_compensation_;
};

}  // namespace opspace
