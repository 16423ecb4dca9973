#pragma once
// Distribution of the augmented object's operational force among the arms (paper section 7,
// eq. 37: F_+ = sum_i F_i, Gamma_i = J_i^T F_i), all at the object's operational point P:
//   minimum total actuator effort: minimize sum_i |J_i^T F_i|^2 subject to sum_i F_i = F_+:
//       F_i = W_i^-1 (sum_j W_j^-1)^-1 F_+,   W_i = J_i J_i^T;
//   internal forces in a virtual-linkage description (Williams & Khatib): a tension t_ij along
//   the line between grasp points g_i and g_j (t > 0 squeezes) adds the wrench pair
//       at g_i: f = t e_ij,  at g_j: f = -t e_ij,   e_ij = (g_j - g_i)/|g_j - g_i|,
//   moved to P ([f; (g - P) x f]); the pair sums to zero, so it never changes F_+.
// Wrenches are [f; m] (base frame) in the rows of the task selection ([v; w] rows).

#include <Eigen/Core>
#include <vector>

#include "opspace/operational_point.hpp"

namespace opspace {

/// Throws std::invalid_argument for sizes or a singular W_i.
std::vector<Eigen::VectorXd> minimumEffortDistribution(const std::vector<Eigen::MatrixXd>& J, const Eigen::VectorXd& F_total);

struct SqueezePair {
  int i = 0, j = 1;       ///< grasp indices
  double tension = 0.0;   ///< N; > 0 squeezes the object between the two grasps
};

/// The internal wrenches at P, one per grasp, for the given tensions (task rows only).
/// Throws std::invalid_argument for a bad index or coincident grasp points.
std::vector<Eigen::VectorXd> internalWrenches(const std::vector<Eigen::Vector3d>& grasp_points, const Eigen::Vector3d& P,
                                              const std::vector<SqueezePair>& pairs, const TaskSelection& task);

/// The tension along the line of grasps i and j carried by distributed forces F (at P),
/// relative to the minimum-effort distribution of their sum: the least-squares tension t with
/// F - F_min(sum F) = t * internalWrenches({i, j, 1}). For two grasps it is exact.
double measuredTension(const std::vector<Eigen::MatrixXd>& J, const std::vector<Eigen::VectorXd>& F,
                       const std::vector<Eigen::Vector3d>& grasp_points, const Eigen::Vector3d& P, const SqueezePair& pair,
                       const TaskSelection& task);

}  // namespace opspace
