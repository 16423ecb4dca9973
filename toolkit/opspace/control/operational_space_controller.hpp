#pragma once
// The paper's unified controller as a sampled, two-rate controller (sections 4 and 5):
//   slow layer (every parameter period): the operational-space model at the current state:
//       Lambda^, mu^, p^ (eqs. 17, 23, 24) and the null-space projector N^T (eq. 26, or J+ /
//       DLS for comparison);
//   fast layer (every servo period): the current x, theta = J_o qdot and
//       F*_motion = a_d + kv (theta_d - theta) + kp e,   e = [x_d - x; rotation-vector error]
//       F*_af     = kf (F_d - F_s) + ki int (F_d - F_s) - kvf theta   (force directions; the
//                   integral is clamped, anti-windup)
//       F_o = eqs. (11)-(13);  Gamma = J_o^T F_o + N^T Gamma_0  (eq. 26)
//       Gamma_0 = kp_posture (q_posture - q) - kd_posture qdot  (a posture and damping task)
//                 - grad U_limits(q)                             (joint-limit potential)
// With gains.decoupled = false it becomes the comparison controller of scenario (b): Lambda^
// frozen at its first value and mu^ = 0 (no dynamic decoupling), gravity still compensated.
// The sensed force F_s is the force the effector applies to the environment, i.e. minus the
// contact wrench the sensor reads on the link (expressed in the base frame at the point).

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>

#include <opspace/control/motion_force.hpp>
#include <opspace/dynamics/operational_point.hpp>
#include <opspace/control/bound_model.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/control/controller.hpp>

namespace opspace {

/// The desired motion of the operational point at time t (base frame).
struct TaskReference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 6, 1> velocity = Eigen::Matrix<double, 6, 1>::Zero();      ///< [v; w]
  Eigen::Matrix<double, 6, 1> acceleration = Eigen::Matrix<double, 6, 1>::Zero();  ///< [a; alpha]
};
using TaskTrajectory = std::function<TaskReference(double t)>;

/// A circle of radius r about `center` in the plane normal to `axis`, period T, starting at
/// center + r * start_direction; the orientation rotates about `axis` by amplitude * sin(2 pi t / T)
/// from R0. Exact velocities and accelerations.
///
/// With `ramp` > 0 the circle starts at rest: the phase rate rises from 0 to 2 pi / T over the
/// first `ramp` seconds with the minimum-jerk profile sigma(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5
/// (tau = t / ramp), so the reference's velocity and acceleration are continuous and zero at
/// t = 0; after the ramp the phase lags the unramped circle's by pi ramp / T. ramp = 0 starts at
/// full speed (a velocity step at t = 0). Before t = 0 the start pose is held.
TaskTrajectory circleTrajectory(const Eigen::Vector3d& center, const Eigen::Vector3d& axis,
                                const Eigen::Vector3d& start_direction, double radius, double period,
                                const Eigen::Matrix3d& R0, double orientation_amplitude, double ramp = 0.0);
/// -grad of the joint-limit potential (see OperationalSpaceGains::k_limit), size nv; zero for
/// joints without finite limits and for models whose q and speeds differ (floating joints).
Eigen::VectorXd jointLimitTorque(const RobotModel& model, const Eigen::VectorXd& q, double k_limit, double margin);

/// A straight line from pose 0 to pose 1: the point moves along the segment and the
/// orientation along the geodesic R(s) = exp(s log(R1 R0^T)) R0, both with the minimum-jerk
/// profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 over `duration`, starting at `t_start`
/// (pose 0 is held before). With `back_and_forth`, pose 1 is held for `dwell` seconds and the
/// same line is run back to pose 0, which is then held. Exact velocities and accelerations.
TaskTrajectory lineTrajectory(const Eigen::Vector3d& p0, const Eigen::Matrix3d& R0, const Eigen::Vector3d& p1,
                              const Eigen::Matrix3d& R1, double t_start, double duration, bool back_and_forth = false,
                              double dwell = 0.0);

/// A constant pose.
TaskTrajectory holdTrajectory(const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation);

struct OperationalSpaceGains {
  double kp = 400.0, kv = 40.0;            ///< motion servo (unit-mass: omega^2, 2 zeta omega)
  double kf = 1.0, ki = 0.0, kvf = 20.0;   ///< force servo
  double integral_limit = 50.0;            ///< anti-windup: |int (F_d - F_s)| <= limit (N s)
  double kp_posture = 0.0, kd_posture = 0.0;
  /// Joint-limit avoidance (added to Gamma_0): the artificial potential
  ///   U = 1/2 k_limit sum_j (rho0 - rho_j)^2 over joints with rho_j < rho0,
  /// rho_j the distance of q_j to its nearer limit; Gamma_0 += -dU/dq.
  double k_limit = 0.0, limit_margin = 0.1;
  /// false: the comparison controller without dynamic decoupling (a hybrid position/force
  /// controller "without dynamics"): Lambda^ frozen at its first value, mu^ = 0, only p^ kept.
  bool decoupled = true;
  /// Two-rate operation (a parameter period > 0; paper §4, Fig. 4): how the servo gets mu.
  /// true (the paper's factoring): the slow layer stores the configuration-only coefficients Pi
  /// of mu = Pi [qdot_i qdot_j] (i <= j) at its q, found by polarization of the quadratic form
  /// mu(q, qdot), and every servo tick applies them to the measured qdot; false: mu held from the
  /// slow layer's tick, like Lambda and p. Single-rate operation evaluates mu at every tick.
  bool factor_velocity_terms = true;
  /// Throws std::invalid_argument for a negative or non-finite gain.
  void validate() const;
};

class OperationalSpaceController final : public Controller {
 public:
  OperationalSpaceController(OperationalPoint point, TaskTrajectory trajectory, const OperationalSpaceGains& gains,
                             GeneralizedSelection selection = GeneralizedSelection::parse("all-motion"),
                             Eigen::Matrix<double, 6, 1> F_desired = Eigen::Matrix<double, 6, 1>::Zero(),
                             NullSpaceInverse null_space = NullSpaceInverse::dynamicallyConsistent());
  std::string name() const override { return "operational-space"; }

  void updateParameters(const ControllerContext& ctx) override;
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override;

  /// A desired force that changes with time (replaces the constant one): e.g. a step.
  void setForceProfile(std::function<Eigen::Matrix<double, 6, 1>(double)> profile) { force_profile_ = std::move(profile); }

  /// Forgets the earlier ticks: the frozen Lambda (gains.decoupled = false), the cached
  /// parameters (with the velocity coefficients Pi), the posture taken at the first tick (not one set by setPosture), the force
  /// integral and its clock, the diagnostics.
  void reset() override;

  /// The posture target of the null-space task (default: the first configuration seen).
  void setPosture(Eigen::VectorXd q_posture) { q_posture_ = std::move(q_posture); }
  /// Optionally, the model whose dynamics are used for the estimates (a perturbed copy of the
  /// simulated robot, same coordinates); by default the simulated robot itself.
  void setEstimateModel(std::shared_ptr<const RobotModel> model) { estimate_model_ = std::move(model); }
  /// Where the slow layer takes Lambda, mu, p and N^T from (default: the kernel, compiled from
  /// the estimate model, and again whenever that model changes; Simbody where the kernel does
  /// not apply).
  void setModelRoute(ModelRoute route);
  /// "kernel" or "simbody": the route the last parameter update used.
  std::string modelRouteInUse() const { return model_source_.inUse(); }

  /// e (6), |F_desired - F_s| in the force directions, |N^T Gamma_0|, and x_d (3).
  std::vector<std::string> diagnosticNames() const override;
  Eigen::VectorXd diagnostics() const override;

  /// The last servo tick's task error e and the null-space torque actually applied.
  const Eigen::Matrix<double, 6, 1>& lastError() const { return error_; }
  const Eigen::VectorXd& lastNullSpaceTorque() const { return null_torque_; }

 private:
  OperationalPoint point_;
  TaskTrajectory trajectory_;
  OperationalSpaceGains gains_;
  GeneralizedSelection selection_;
  Eigen::Matrix<double, 6, 1> F_desired_;
  std::function<Eigen::Matrix<double, 6, 1>(double)> force_profile_;
  bool frozen_ = false;
  NullSpaceInverse null_space_;
  std::shared_ptr<const RobotModel> estimate_model_;
  BoundModel model_source_;   ///< the slow layer's (estimate) model
  BoundModel servo_source_;   ///< the measured robot's task kinematics
  std::optional<Eigen::VectorXd> q_posture_;
  bool posture_from_first_tick_ = false;
  bool have_parameters_ = false;
  TaskDynamicsEstimate estimate_;
  Eigen::MatrixXd N_T_;
  Eigen::MatrixXd Pi_;          ///< mu = Pi_ [qdot_i qdot_j] at the slow layer's q (two-rate, factored)
  bool factored_ = false;       ///< the last parameter update stored Pi_
  Eigen::VectorXd qq_;          ///< the servo's velocity products, sized once
  /// The kernel's workspace and coefficients for Pi (OperationalSpaceKernel::updateCoefficients)
  /// when the slow layer's model is on the kernel route; made at the first two-rate update.
  struct KernelCoefficients;
  std::shared_ptr<KernelCoefficients> kernel_coefficients_;
  /// Pi_ at q: by the kernel's velocity passes where the route is the kernel and q is regular, else
  /// by polarization of `model`'s mu (n(n+1)/2 evaluations at unit velocities).
  void factorVelocityTerms(const Model& model, const Eigen::VectorXd& q, const OperationalSpaceOptions& options);
  Eigen::Matrix<double, 6, 1> integral_ = Eigen::Matrix<double, 6, 1>::Zero();
  double last_t_ = 0;
  Eigen::Matrix<double, 6, 1> error_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::VectorXd null_torque_;
  double force_error_norm_ = 0;
  Eigen::Vector3d x_desired_ = Eigen::Vector3d::Zero();
};

}  // namespace opspace
