#pragma once
// Distribution of the augmented object's operational force among the arms (paper section 7,
// eq. 37: F_+ = sum_i F_i, Gamma_i = J_i^T F_i), all at the object's operational point P, and the
// internal forces between the grasps in the virtual-linkage description (Williams & Khatib,
// the paper's ref. 27).
//
// Internal forces. A tension t_ij along the line between grasp points g_i and g_j (t > 0
// squeezes) is the wrench pair
//     at g_i: f = t e_ij,  at g_j: f = -t e_ij,   e_ij = (g_j - g_i)/|g_j - g_i|,
// moved to P ([f; (g - P) x f]); the pair sums to zero, so it never changes F_+.
// Reading tensions back (VirtualLinkage::tensions) uses the grasp forces only: the stacked
// forces f = [f_1; ...; f_N] split into a rigid-body part {a + w x (g_i - c)}, which carries the
// resultant, and the tension pairs U t. The two subspaces are orthogonal (e_ij . (a - a) = 0 and
// e_ij . (w x (g_i - g_j)) = 0), so t = U^+ f, whatever the arms' weighting. For two grasps,
// t = e_12 . (f_1 - f_2) / 2. Two grasps, or three that are not collinear, make U full column
// rank and the split exact; with four or more the pairs are redundant and t is the minimum-norm
// set. The grasp moments are internal too but are not regulated here: they stay with the
// distribution's choice.
//
// Minimum total actuator effort: minimize sum_i |J_i^T F_i|^2 subject to sum_i F_i = F_+:
//     F_i = W_i^-1 (sum_j W_j^-1)^-1 F_+,   W_i = J_i J_i^T;
// with commanded tensions as extra equality constraints R_c f = t_c, the same problem solved
// through its KKT system: F = W^-1 C^T (C W^-1 C^T)^-1 d, C = [I ... I; R_c], d = [F_+; t_c].
// Wrenches are [f; m] (base frame) in the rows of the task selection ([v; w] rows).

#include <Eigen/Core>
#include <vector>

#include <opspace/dynamics/operational_point.hpp>

namespace opspace {

struct SqueezePair {
  int i = 0, j = 1;       ///< grasp indices (0-based)
  double tension = 0.0;   ///< N; > 0 squeezes the object between the two grasps
};

/// The internal wrenches at P, one per grasp, for the given tensions (task rows only).
/// Throws std::invalid_argument for a bad index or coincident grasp points.
std::vector<Eigen::VectorXd> internalWrenches(const std::vector<Eigen::Vector3d>& grasp_points, const Eigen::Vector3d& P,
                                              const std::vector<SqueezePair>& pairs, const TaskSelection& task);

/// The virtual linkage of N grasps: one tension member per pair i < j, in the order
/// (0,1), (0,2), ..., (1,2), ...
class VirtualLinkage {
 public:
  /// Throws std::invalid_argument for fewer than two grasps, coincident grasps, or a task
  /// without force rows (an orientation-only task transmits no tension).
  VirtualLinkage(std::vector<Eigen::Vector3d> grasp_points, const Eigen::Vector3d& P, TaskSelection task);

  size_t grasps() const { return grasps_.size(); }
  size_t members() const { return members_.size(); }
  /// The member index of grasps (i, j) in either order; throws std::invalid_argument.
  size_t member(int i, int j) const;
  const SqueezePair& memberPair(size_t k) const { return members_[k]; }

  /// The member tensions carried by distributed wrenches F (at P, task rows), t = U^+ f.
  Eigen::VectorXd tensions(const std::vector<Eigen::VectorXd>& F) const;
  /// The rows of U^+ for the given members, acting on the stacked wrenches [F_1; ...; F_N]
  /// (zero on the moment rows): R_c with R_c [F_1; ...; F_N] = the members' tensions.
  Eigen::MatrixXd tensionReader(const std::vector<size_t>& members) const;
  /// Adds tension pairs to F so that the commanded members carry exactly the commanded
  /// tensions (the net wrench is unchanged). Throws std::invalid_argument if the commanded
  /// members are not independent.
  void setTensions(std::vector<Eigen::VectorXd>& F, const std::vector<SqueezePair>& commanded) const;

 private:
  std::vector<Eigen::Vector3d> grasps_;
  Eigen::Vector3d P_;
  TaskSelection task_;
  std::vector<SqueezePair> members_;
  Eigen::MatrixXd U_;      ///< (m N) x members: the unit pairs, stacked full task-row wrenches at P
  Eigen::MatrixXd reader_; ///< members x (m N): U_f^+ on the force rows, zero on the moment rows
};

/// Minimum total effort without internal-force constraints. Throws std::invalid_argument for
/// sizes, a non-finite force or an arm singular at its grasp (W_i not invertible).
std::vector<Eigen::VectorXd> minimumEffortDistribution(const std::vector<Eigen::MatrixXd>& J, const Eigen::VectorXd& F_total);

/// Minimum total effort with the commanded members' tensions as constraints (the other
/// members are free). Throws std::invalid_argument as above, or for dependent members.
std::vector<Eigen::VectorXd> minimumEffortDistribution(const std::vector<Eigen::MatrixXd>& J, const Eigen::VectorXd& F_total,
                                                       const VirtualLinkage& linkage, const std::vector<SqueezePair>& commanded);

}  // namespace opspace
