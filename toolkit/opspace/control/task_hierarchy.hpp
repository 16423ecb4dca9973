#pragma once
// Task hierarchies of any depth with dynamically consistent null spaces (the extension of
// paper section 5, eq. 26, to several priority levels). For levels i = 1..k, in priority order:
//   J_{i|p}   = J_i N_p                      (N_p = N_1 N_2 ... N_{i-1}, N_1 = I at the top)
//   Lambda_{i|p} = (J_{i|p} A^-1 J_{i|p}^T)^+  (pseudo-inverse: a level may be rank deficient,
//                                             e.g. when it conflicts with the levels above)
//   Jbar_{i|p} = A^-1 J_{i|p}^T Lambda_{i|p},  N_i = I - Jbar_{i|p} J_{i|p}
//   F_i = Lambda_{i|p} (xddot*_i - Jdot_i qdot - J_i A^-1 (Gamma_{<i} - b - g))
//   Gamma = sum_i J_{i|p}^T F_i
// so that every level gets its desired acceleration as far as the levels above allow, and no
// level disturbs any level above it (J_j A^-1 J_{i|p}^T = 0 for j < i).

#include <Eigen/Core>
#include <string>
#include <vector>

#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/dynamics/regularized_inverse.hpp>

namespace opspace {

struct HierarchyLevel {
  std::string name;
  Eigen::MatrixXd J;            ///< m_i x n
  Eigen::VectorXd Jdot_qdot;    ///< m_i
  Eigen::VectorXd xddot_star;   ///< desired task acceleration, m_i
  /// How Lambda_{i|p} is formed from the eigenvalues l of its inverse (regularized_inverse.hpp;
  /// l_max: the largest eigenvalue of the level's unprojected J A^-1 J^T):
  ///   truncate: 1/l, with l counted as zero below parameter * l_max (parameter 0: the call's
  ///             relative_rank_tolerance); the default;
  ///   damp:     l / (l^2 + rho^2), rho = parameter * l_max (damped least squares);
  ///   exact:    1/l for every l, with no rank check (the naive inverse, for comparisons only).
  /// Whatever the choice, no level disturbs the levels above it.
  RegularizedInverse inverse = RegularizedInverse::truncate();
};

struct HierarchyResult {
  Eigen::VectorXd tau;               ///< Gamma, n
  std::vector<int> rank;             ///< rank of each level's J_{i|p} A^-1 J_{i|p}^T
  /// N_1 N_2 ... N_k (n x n): tau + N^T Gamma_0 leaves every exact (Pseudo, Plain) level's
  /// acceleration alone; e.g. Gamma_0 = A qddot*_0 + b + g for a joint task below all levels.
  Eigen::MatrixXd N;
};

/// An eigenvalue of a level's projected J A^-1 J^T counts as zero below
/// relative_rank_tolerance times the largest eigenvalue of its unprojected J A^-1 J^T.
/// Throws std::invalid_argument for sizes that do not match n or non-finite inputs.
HierarchyResult composeHierarchy(const JointSpaceDynamics& dynamics, const std::vector<HierarchyLevel>& levels,
                                 double relative_rank_tolerance = 1e-9);

}  // namespace opspace
