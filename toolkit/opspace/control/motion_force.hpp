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

/// How Gamma_0 is projected in eq. (19): Gamma = J^T F + (I - J^T J#^T) Gamma_0.
enum class NullSpaceInverse {
  DynamicallyConsistent,  ///< J# = Jbar = A^-1 J^T Lambda (eq. 21): Theorem 1
  PseudoInverse,          ///< J# = J^T (J J^T)^-1: kinematic, leaks into the task
  DampedLeastSquares,     ///< J# = J^T (J J^T + rho^2 I)^-1
};
const char* toString(NullSpaceInverse k);
NullSpaceInverse parseNullSpaceInverse(const std::string& text);  ///< throws std::invalid_argument

/// N^T = I - J^T J#^T for the chosen inverse. `A` is needed for the dynamically consistent one;
/// `rho` for damped least squares (absolute, in the units of J).
Eigen::MatrixXd nullSpaceProjector(const Eigen::MatrixXd& J, const Eigen::MatrixXd& A, NullSpaceInverse kind,
                                   double rho = 0.0);

}  // namespace opspace
