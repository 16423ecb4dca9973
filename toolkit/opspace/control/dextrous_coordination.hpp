#pragma once
// Dextrous dynamic coordination of a macro/mini system (paper section 6.1, eqs. 30-32), on
// top of the operational-space controller for any task selection (base frame):
//   Gamma = J^T (Lambda F* + mu + p) + N^T (g + Gamma_0),   N^T = I - J^T Jbar^T  (eq. 26)
//   F*    = a_d + kv (v_d - J qdot) + kp e
//   Gamma_0 = Gamma_dextrous + Gamma_limits - A kd_null qdot
//   Gamma_dextrous = -grad V,  V = k_d sum_{mini i} (q_i - q*_i)^2                  (eqs. 30-31)
//                    q*_i = (qmax_i + qmin_i)/2, the mid-range of eq. 30, unless a target
//                    posture is given (DextrousGains::target): a mini whose mid-range is its
//                    own singularity (a planar arm with symmetric limits, stretched at q = 0)
//                    needs a bent posture there instead, or eq. 30 drives it into the singularity
//   Gamma_limits   = -grad of 1/2 k_limit sum (rho0 - rho_i)^2 over joints within rho0 of a
//                    limit (the artificial potential of jointLimitTorque)
// N^T (.) is eq. 32: it cannot change the task acceleration (Theorem 1). With k_d = 0 and
// k_limit = 0 the controller is the plain redundant operational-space controller with a
// damped self-motion: the "without coordination" case.
//
// Two ways to apply the potential (DextrousGains::coordination):
//   potential  eq. 31 as written: Gamma_0 = -grad V (torque; k_d in N m / rad^2). One k_d acts
//              on joints whose null-space inertias differ by decades (a light mini on a heavy
//              macro), so it is either too weak to hold the mini or stiff and underdamped.
//   decoupled  the same potential as a desired acceleration of the mini's joints in the null
//              space of the task: a second, dynamically consistent level (task_hierarchy.hpp)
//                qddot*_mini = -grad V - kd_null qdot_mini          (k_d in 1/s^2)
//              with Gamma_0 = J_m|1^T Lambda_m|1 (qddot*_mini - ...), J_m|1 = S_mini N, and a
//              third level, qddot* = -kd_null qdot, for any self-motion left. Wherever the null
//              space reaches the mini's joints, they then move as a critically damped system
//              (kd_null = 2 sqrt(2 k_d)) towards q*, whatever the inertias; the task level is the
//              same J^T (Lambda F* + mu + p), and levels 2-3 act through N^T (eq. 32).
// In both, the joint-limit potential enters as a torque (potential) or an acceleration (decoupled).

#include <Eigen/Core>
#include <string>
#include <vector>

#include <opspace/control/operational_space_controller.hpp>

namespace opspace {

enum class DextrousCoordination { Potential, Decoupled };

struct DextrousGains {
  double kp = 400.0, kv = 40.0;     ///< task servo
  DextrousCoordination coordination = DextrousCoordination::Potential;
  double k_dextrous = 0.0;          ///< k_d of eq. 30 (N m / rad^2); 0: no coordination
  double k_limit = 0.0, limit_margin = 0.1;
  double kd_null = 10.0;            ///< self-motion damping (1/s)
  /// q* of eq. 30, one per mini coordinate (rad or m); empty: the mid-range of the limits.
  std::vector<double> target;
  void validate() const;            ///< throws std::invalid_argument naming the gain
};

class DextrousCoordinationController final : public Controller {
 public:
  /// `mini`: the mini's coordinate indices; their mid-range comes from the model's limits
  /// (each must be finite: checked at the first tick).
  DextrousCoordinationController(OperationalPoint point, TaskTrajectory trajectory, std::vector<int> mini,
                                 const DextrousGains& gains);
  std::string name() const override { return "dextrous"; }
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override;
  /// Where the model comes from at each tick (default: the kernel; Simbody where it does not
  /// apply), and the route in use.
  void setModelRoute(ModelRoute route) { model_source_.setRoute(route); }
  std::string modelRouteInUse() const { return model_source_.inUse(); }

  /// e (task rows, as a norm), the mini's worst deviation from q* as a fraction of its
  /// half-range, V (eq. 30 with k_d = 1), |Gamma_nd| (eq. 32), and the effective mass along the
  /// desired velocity direction for the combined system and for the mini alone (NaN-free: 0
  /// when the desired velocity is zero), and x_d (3).
  std::vector<std::string> diagnosticNames() const override;
  Eigen::VectorXd diagnostics() const override;

  /// q* of eq. 30 for each mini coordinate (the target, or the limits' mid-range).
  Eigen::VectorXd posture(const RobotModel& model) const;
  /// -grad V of eq. 30 at q (zero on the macro's coordinates).
  Eigen::VectorXd dextrousTorque(const RobotModel& model, const Eigen::VectorXd& q) const;
  /// The null-space torque N^T (g + Gamma_0) of the last tick.
  const Eigen::VectorXd& lastNullSpaceTorque() const { return null_torque_; }

 private:
  OperationalPoint point_;
  TaskTrajectory trajectory_;
  std::vector<int> mini_;
  DextrousGains gains_;
  Eigen::VectorXd null_torque_;
  BoundModel model_source_;
  double e_norm_ = 0, deviation_ = 0, V_ = 0, nd_norm_ = 0, m_combined_ = 0, m_mini_ = 0;
  Eigen::Vector3d x_desired_ = Eigen::Vector3d::Zero();
};

}  // namespace opspace
