#pragma once
// Unified motion and force control (paper section 4, eqs. 10-14) and the null-space projectors
// of section 5 (eqs. 19, 26). Work in progress for issue #5: the composition and the
// projectors; the servos, task hierarchies and scenarios follow.
//
// The generalized selection matrix of a task frame S (rotation R_BS of the frame in the base):
//   Omega     = blockdiag(R_BS Sigma_f R_BS^T, R_BS Sigma_m R_BS^T)     motion directions
//   Omega_bar = I - Omega                                               force directions
// with Sigma_f, Sigma_m diagonal 0/1 (1 = motion controlled) along the frame's axes, so that a
// force subspace of any dimension 0-6, for forces and moments, can sit in a frame of any
// orientation. All vectors are basic ones, [force; moment] and [v; w] in the base frame.
//   F_o = F_motion + F_active-force                                     eq. (11)
//   F_motion       = Lambda^ Omega F*_motion + mu^ + p^                  eq. (12)
//   F_active-force = Lambda^ Omega_bar F*_af + Omega_bar F_desired       eq. (13)
//   Gamma = J_o^T F_o                                                   eq. (14)

#include <Eigen/Core>
#include <array>
#include <string>

#include <opspace/dynamics/regularized_inverse.hpp>

namespace opspace {

class GeneralizedSelection {
 public:
  /// `motion` flags for (x, y, z, rx, ry, rz) of frame S; R_BS must be a rotation
  /// (throws std::invalid_argument otherwise).
  GeneralizedSelection(const std::array<bool, 6>& motion, const Eigen::Matrix3d& R_BS = Eigen::Matrix3d::Identity());
  /// "all-motion", or a list of force-controlled axes such as "fz" or "fz,mx,my" (frame S).
  static GeneralizedSelection parse(const std::string& force_axes, const Eigen::Matrix3d& R_BS = Eigen::Matrix3d::Identity());

  const Eigen::Matrix<double, 6, 6>& omega() const { return omega_; }
  const Eigen::Matrix<double, 6, 6>& omegaBar() const { return omega_bar_; }
  int forceDimension() const { return force_dim_; }

 private:
  Eigen::Matrix<double, 6, 6> omega_, omega_bar_;
  int force_dim_ = 0;
};

/// Estimates of the task dynamics (possibly from a perturbed model).
struct TaskDynamicsEstimate {
  Eigen::Matrix<double, 6, 6> Lambda;
  Eigen::Matrix<double, 6, 1> mu, p;
};

/// eqs. (11)-(13). Throws std::invalid_argument for non-finite inputs.
Eigen::Matrix<double, 6, 1> composeMotionForce(const TaskDynamicsEstimate& estimate, const GeneralizedSelection& selection,
                                               const Eigen::Matrix<double, 6, 1>& F_motion_star,
                                               const Eigen::Matrix<double, 6, 1>& F_force_star,
                                               const Eigen::Matrix<double, 6, 1>& F_desired);

/// How Gamma_0 is projected in eq. (19): Gamma = J^T F + (I - J^T J#^T) Gamma_0, with the
/// generalized inverse
///   J# = W^-1 J^T (J W^-1 J^T)^reg
/// where the metric W is A (dynamic: J# = Jbar, eq. 21, Theorem 1) or I (kinematic), and
/// (.)^reg is a RegularizedInverse (one vocabulary with the operational-space model and the
/// task hierarchy) of the m x m matrix M = J W^-1 J^T, eigenvalue by eigenvalue with the scale
/// l_max = the largest eigenvalue of M. The classic choices:
///   "dynamically-consistent"      dynamic, exact      J# = Jbar: no leak into the task
///   "pseudo-inverse"              kinematic, exact    J# = J^+ = J^T (J J^T)^-1: leaks
///   "damped-least-squares[:rho]"  kinematic, damp     J# = J^T (J J^T)^damp, rho relative to
///                                                     l_max (default 1e-2): leaks, bounded
/// and in general "dynamically-consistent:<inverse>" or "kinematic:<inverse>" with <inverse>
/// a RegularizedInverse text (exact, truncate[:t], damp[:rho]).
struct NullSpaceInverse {
  enum class Metric { Dynamic, Kinematic };
  Metric metric = Metric::Dynamic;
  RegularizedInverse inverse = RegularizedInverse::exact();

  static NullSpaceInverse dynamicallyConsistent(RegularizedInverse inv = RegularizedInverse::exact()) {
    return {Metric::Dynamic, inv};
  }
  static NullSpaceInverse pseudoInverse() { return {Metric::Kinematic, RegularizedInverse::exact()}; }
  static NullSpaceInverse dampedLeastSquares(double relative_rho = 1e-2) {
    return {Metric::Kinematic, RegularizedInverse::damp(relative_rho)};
  }
  /// True for J# = Jbar exactly (the operational-space model's own N^T).
  bool isJbar() const { return metric == Metric::Dynamic && inverse.method == RegularizedInverse::Method::Exact; }

  /// The text forms above; throws BadInput naming the text.
  static NullSpaceInverse parse(const std::string& text);
  /// The canonical text: "dynamically-consistent", "pseudo-inverse", "damped-least-squares:0.01",
  /// "kinematic:truncate", "dynamically-consistent:damp:0.001".
  std::string describe() const;
  bool operator==(const NullSpaceInverse& o) const { return metric == o.metric && inverse == o.inverse; }
  bool operator!=(const NullSpaceInverse& o) const { return !(*this == o); }
};

/// N^T = I - J^T J#^T for the chosen inverse (`A` is read only by the dynamic metric). Throws
/// BadInput for mismatched sizes or an A that is not positive definite, and Singular when the
/// exact inverse meets a rank-deficient J W^-1 J^T (an eigenvalue <= 1e-8 l_max, the model's
/// rank test; in a simulation that ends the run with its partial trajectory).
Eigen::MatrixXd nullSpaceProjector(const Eigen::MatrixXd& J, const Eigen::MatrixXd& A, const NullSpaceInverse& kind);

}  // namespace opspace
