#pragma once
// Control at kinematic singularities (paper section 5.3), and the three usual fixes it is
// compared with. One operational point, any task selection (the rows of [v; w] it keeps).
//
// Outside the neighbourhood D_s = { q : |s(q)| <= eta } (eq. 28) of one singularity factor s(q)
// (toolkit/dynamics/singularity_measures: a closed form, or the signed sigma_min of J of any
// robot, numeric_singularities; the controller follows the factor along the run, so a
// sign that only a path can give stays continuous), every strategy is the operational-space controller
//   Gamma = J^T F + N^T Gamma_0,  F = Lambda (F* - Jdot qdot + J A^-1 (b + g)) = Lambda F* + mu + p
// (eqs. 16-26) with F* = a_d + kv (v_d - J qdot) + kp e and a posture task Gamma_0 in the null
// space; they differ in how Lambda is formed from the eigenvalues l of Lambda^-1 = J A^-1 J^T:
//   naive:      1/l                  (the textbook inverse; blows up at the singularity)
//   dls:        l / (l^2 + rho^2)    (damped least squares, rho = `damping`)
//   truncation: 1/l, or 0 for l below `truncation` (threshold truncation)
// Both thresholds are absolute, in the units of Lambda^-1's eigenvalues (1/kg for a direction
// of motion, 1/(kg m^2) for a rotation, mixed in general: `opspace singularities` prints them
// along a sweep, which is how a user picks values that act at the neighbourhood's boundary).
//   consistent: 1/l (exact) outside D_s, and the paper's method inside it:
//     the task is split with the SVD J = U S V^T into the singular direction u (last column
//     of U) and the subspace U_perp orthogonal to it;
//     level 1: the motion in U_perp (J_perp = U_perp^T J), controlled with the redundant-arm
//              law (the arm is redundant with respect to it);
//     level 2: s itself as a task coordinate, J_s = ds/dq, acting through the dynamically
//              consistent null space of level 1, with the command
//                cross:    sddot* = kv_s (sdot_d - sdot), sdot_d = sign * rate; the sign
//                          selects the side (posture) the arm leaves D_s on; by default it
//                          is the sign of sdot at entry and the rate is |sdot| at entry,
//                          i.e. the rate the desired motion had at |s| = eta (smooth);
//                approach: sddot* = -kp_s s - kv_s sdot (move into the singularity);
//                stay-out: sddot* = kp_s (sign_entry eta_out - s) - kv_s sdot;
//              its Lambda is damped (a factor whose gradient lies in the span of level 1, as
//              the PUMA wrist does, then gets no authority instead of a spike);
//     level 3: the posture task in what remains.
//     Transition: Gamma = w Gamma_inside + (1 - w) Gamma_outside, with w = 1 for |s| <= eta,
//     0 for |s| >= eta_out = eta (1 + band), and the C1 smoothstep between; Gamma is then a
//     continuous function of the state, so a servo tick changes it by at most its Lipschitz
//     constant times the motion over the tick (measured: docs/singularities.md).
// Every strategy uses the same A, b, g, J, Jdot qdot, gains and posture task.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include <opspace/control/operational_space_controller.hpp>
#include <opspace/dynamics/numeric_singularities.hpp>
#include <opspace/dynamics/singularity_measures.hpp>

namespace opspace {

enum class SingularityStrategy { Consistent, Naive, DampedLeastSquares, Truncation };
const char* toString(SingularityStrategy s);
SingularityStrategy parseSingularityStrategy(const std::string& text);  ///< throws std::invalid_argument

enum class SingularityCommand { Cross, Approach, StayOut };
const char* toString(SingularityCommand c);
SingularityCommand parseSingularityCommand(const std::string& text);  ///< throws std::invalid_argument

struct SingularityControlOptions {
  SingularityStrategy strategy = SingularityStrategy::Consistent;
  /// The robot's singularity factors: closed forms (AnalyticSingularityModel; for the shipped
  /// robots systems/ finds them by structure: findAnalyticSingularities), the numeric factor of
  /// any robot (NumericSingularityModel, "sigma_min"), or both (singularityModelFor).
  std::shared_ptr<const SingularityModel> singularities;
  std::string factor;         ///< one of singularities->factorNames(), e.g. "wrist", "elbow", "sigma_min"
  double eta = 0.05;          ///< D_s half-width, in the factor's units (eq. 28)
  double band = 0.5;          ///< blending band: eta_out = eta (1 + band)
  SingularityCommand command = SingularityCommand::Cross;
  double rate = 0.0;          ///< |sdot_d| for cross; 0: |sdot| at entry (at least min_rate)
  double min_rate = 0.05;     ///< floor of the entry rate (s units per second)
  int rate_sign = 0;          ///< +1 / -1: sign of sdot_d; 0: the sign of sdot at entry
  double kp_s = 100.0, kv_s = 20.0;
  double s_damping = 1e-3;    ///< level 2's damping, relative to its unprojected l_max
  double damping = 0.1;       ///< dls: rho, absolute (units of Lambda^-1)
  double truncation = 0.02;   ///< truncation: eigenvalues of Lambda^-1 below this are dropped
  /// Numeric factor (sigma_min) only: inside the blended region (|s| < eta (1 + band)) use
  /// s = u^T J(q) v on the singular pair latched at the entry (smooth), released once both it
  /// and the followed sigma_min are beyond the region (so w stays continuous). false: the followed sigma_min throughout,
  /// which is a cone at a singular set of codimension two (the Panda's flange task; measured
  /// there: a 647 N m torque step at the apex), kept to show what the latch does.
  bool latch_pair = true;
  double kp = 400.0, kv = 40.0;                 ///< task servo
  double kp_posture = 0.0, kd_posture = 5.0;    ///< posture task (joint accelerations)
  /// Throws std::invalid_argument naming the option.
  void validate() const;
};

/// One entry into or exit from D_s (|s| <= eta), at a servo tick.
struct NeighbourhoodEvent {
  double t = 0;
  bool entered = false;
  double s = 0;  ///< s at that tick
};

class SingularityController final : public Controller {
 public:
  /// Throws std::invalid_argument for bad options, an unknown factor, a trajectory-less call, or
  /// a task frame other than the base frame.
  SingularityController(OperationalPoint point, TaskTrajectory trajectory, SingularityControlOptions options);
  std::string name() const override { return "singularity"; }
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override;

  void setPosture(Eigen::VectorXd q_posture) { q_posture_ = std::move(q_posture); }
  /// Forgets the earlier ticks: the posture taken at the first tick (not one set by setPosture),
  /// the latched crossing command, the neighbourhood state and events, the running peaks.
  void reset() override;

  /// s, sdot, w, inside (0/1), |e|, the error along u and orthogonal to it, sigma_min(J), the
  /// running peak |Gamma|_inf and peak per-tick change |dGamma|_inf, and x_d (3).
  std::vector<std::string> diagnosticNames() const override;
  Eigen::VectorXd diagnostics() const override;

  const std::vector<NeighbourhoodEvent>& events() const { return events_; }
  double peakTorque() const { return peak_tau_; }
  double peakTorqueStep() const { return peak_step_; }
  /// The largest per-tick change |dGamma|_inf over ticks where w changed (the transitions).
  double peakTransitionStep() const { return peak_transition_step_; }
  /// The largest error orthogonal to the singular direction (|U_perp^T e|) over the run.
  double peakPerpendicularError() const { return peak_perp_error_; }
  /// The blend weight of the consistent strategy at |s| (1 inside D_s, 0 beyond eta_out).
  double blendWeight(double abs_s) const;

 private:
  OperationalPoint point_;
  TaskTrajectory trajectory_;
  SingularityControlOptions options_;
  BoundModel model_source_;
  std::optional<Eigen::VectorXd> q_posture_;
  bool posture_from_first_tick_ = false;
  bool in_region_ = false;     ///< w > 0 at the last tick (consistent strategy)
  bool inside_ = false;        ///< |s| <= eta at the last tick
  bool first_tick_ = true;
  double entry_sign_ = 1.0, entry_rate_ = 0.0, entry_rate_sign_ = 1.0;
  double s_ = 0, sdot_ = 0, w_ = 0, last_w_ = 0, sigma_min_ = 0;
  double e_norm_ = 0, e_along_ = 0, e_perp_ = 0;
  double peak_tau_ = 0, peak_step_ = 0, peak_transition_step_ = 0, peak_perp_error_ = 0;
  Eigen::VectorXd last_tau_;
  std::optional<SingularityFactors> last_factors_;  ///< at the previous tick (follow())
  const NumericSingularityModel* numeric_ = nullptr;  ///< the factor is sigma_min and latch_pair is set
  Eigen::VectorXd latched_u_, latched_v_;             ///< sigma_min's pair, latched at the entry
  Eigen::Vector3d x_desired_ = Eigen::Vector3d::Zero();
  std::vector<NeighbourhoodEvent> events_;
};

}  // namespace opspace
