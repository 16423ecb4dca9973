#pragma once
// Theorem 2 (paper section 6, eq. 29), the reduced effective inertia of macro/mini systems.
// With q = (q_M, q_m), A = [A_MM A_Mm; A_mM A_mm], J = [J_M J_m] at one configuration:
//   combined:    Lambda^-1      = J A^-1 J^T
//   mini alone:  Lambda_m^-1    = J_m A_mm^-1 J_m^T   (macro joints locked: the mini on a fixed
//                                                      base at the mount's current pose)
//   macro alone: Lambda_M^-1    = J_M A_MM^-1 J_M^T   (mini joints locked: a rigid payload)
// Block inversion gives the closed form of the difference (docs/macro_mini.md):
//   Lambda^-1 - Lambda_m^-1 = Jt_M S^-1 Jt_M^T >= 0,
//   S = A_MM - A_Mm A_mm^-1 A_mM (Schur complement, > 0),  Jt_M = J_M - J_m A_mm^-1 A_mM,
// so Lambda <= Lambda_m in the Loewner order and lambda_k(Lambda) <= lambda_k(Lambda_m) for
// every k (eq. 29). Jt_M is the velocity the macro gives the effector when the mini's joints
// are free (unactuated): equality holds exactly when Jt_M = 0, along a direction u exactly
// when u^T Jt_M = 0.

#include <Eigen/Core>
#include <vector>

namespace opspace {

struct ReducedInertiaCheck {
  Eigen::MatrixXd Lambda_inv, Lambda_mini_inv, Lambda_macro_inv;  ///< m x m
  /// Ascending eigenvalues of Lambda^-1 and Lambda_m^-1: eq. (29) is mu_k >= mu_mini_k for
  /// every k (the k-th largest eigenvalue of Lambda is 1/mu_k).
  Eigen::VectorXd mu, mu_mini;
  /// Relative margin per k, numbered like eq. (29) (k = 1: the largest eigenvalue of Lambda):
  /// 1 - lambda_k(Lambda) / lambda_k(Lambda_m) = 1 - mu_mini / mu, in [0, 1]; 1 where the mini
  /// is singular (lambda_k(Lambda_m) infinite).
  Eigen::VectorXd relative_margin;
  int worst_k = 0;                 ///< 1-based, eq. (29) numbering
  double worst_margin = 0;         ///< its relative margin
  double loewner_min = 0;          ///< smallest eigenvalue of Lambda^-1 - Lambda_m^-1
  double closed_form_residual = 0; ///< |(Lambda^-1 - Lambda_m^-1) - Jt_M S^-1 Jt_M^T|_max
  double free_mini_jacobian_norm = 0;  ///< |Jt_M|_max: 0 <=> equality
  double tolerance = 0;            ///< round-off allowance on eigenvalues of Lambda^-1
  bool mini_singular = false;      ///< Lambda_m^-1 rank deficient (the mini cannot span the task)
  bool holds = false;              ///< eq. (29) and the Loewner order, within `tolerance`
};

/// Throws std::invalid_argument for inconsistent sizes, overlapping or incomplete index sets,
/// or an A that is not positive definite.
ReducedInertiaCheck checkReducedInertia(const Eigen::MatrixXd& A, const Eigen::MatrixXd& J,
                                        const std::vector<int>& macro, const std::vector<int>& mini);

/// 1 / (u^T Lambda^-1 u) for a unit direction u: the effective mass (or inertia) along u;
/// +inf when u^T Lambda^-1 u <= 0 (u cannot be moved).
double effectiveMass(const Eigen::MatrixXd& Lambda_inv, const Eigen::VectorXd& u);

/// The general statement of Theorem 2: the first index k of the smallest distal set of joints
/// (columns k..n-1 of J, for a serial chain in base-to-tip order) whose Jacobian still has
/// full row rank m (singular values above relative_tolerance * the largest). -1 if none.
int smallestDistalSpanningSet(const Eigen::MatrixXd& J, double relative_tolerance = 1e-9);

}  // namespace opspace
