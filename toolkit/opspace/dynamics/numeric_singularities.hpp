#pragma once
// The numeric singularity factor of any robot (paper section 5.3, eqs. 27-28), for the tasks
// that have no closed-form det J (singularity_measures.hpp has the interface and the closed
// forms' place):
//   s(q) = sigma_min(J), the smallest singular value of the task Jacobian J (m x n, m <= n),
//          signed: J = U S V^T, s = u^T J v with u, v the last singular pair;
//   sign:  square J: the sign of det J, so s is a function of q that changes sign where the
//          arm crosses the singular set (det J = constant * s, constant = the other singular
//          values' product);
//          redundant J: no function of q alone can carry a sign (sigma_min >= 0 and
//          det(J J^T) >= 0), so evaluate() gives +sigma_min and follow() continues the pair
//          (u, v) from the previous point of a path (u_prev^T u >= 0, then v_prev^T v >= 0):
//          where the path crosses a singular set of codimension one in q (the Panda's stretched
//          elbow for its wrist point), s then changes sign as the analytic branch does;
//   gradient, analytic for a simple singular value: ds/dq_k = u^T (dJ/dq_k) v, with dJ/dq_k in
//          closed form from the kinematic tree (KinematicTree::jacobianDerivatives).
// J is the geometric Jacobian [v; w] of the point in the task frame, rows selected: the
// kinematic singularities. (An Euler-angle or other representation E(x) adds its own
// singularities to the task coordinates' Jacobian; those are E's, not the arm's.)
// Where sigma_min is repeated (sigma_{m-1} = sigma_m) its gradient is not defined; gap() says
// how far from repeated it is.

#include <memory>
#include <string>

#include <opspace/dynamics/kinematic_tree.hpp>
#include <opspace/dynamics/operational_point.hpp>
#include <opspace/dynamics/singularity_measures.hpp>
#include <opspace/model/robot_model.hpp>

namespace opspace {

class NumericSingularityModel final : public SingularityModel {
 public:
  /// The factor's name, the same for every robot.
  static constexpr const char* kFactor = "sigma_min";
  /// Throws BadInput for a point on an unknown link or a task with more rows than the robot has
  /// coordinates, Unsupported for a description the kinematic tree cannot take (floating or
  /// planar joints, mimic joints, kinematic loops).
  NumericSingularityModel(const RobotModel& robot, OperationalPoint point);

  std::string robot() const override { return robot_; }
  bool appliesTo(const OperationalPoint& point) const override;
  std::string task() const override { return task_; }
  std::vector<std::string> factorNames() const override { return {kFactor}; }
  SingularityFactors evaluate(const Eigen::VectorXd& q, double eta = 0.05) const override;
  /// Throws BadInput for a `previous` without this task's singular pair (another model's factors).
  SingularityFactors follow(const Eigen::VectorXd& q, double eta, const SingularityFactors& previous) const override;
  bool analytic() const override { return false; }

  /// The task Jacobian at q (m x n): the matrix whose smallest singular value the factor is.
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& q) const;
  /// The factor of a fixed singular pair, s(q) = u^T J(q) v with its gradient u^T (dJ/dq_k) v:
  /// a smooth function of q (linear in J) that equals sigma_min where (u, v) is J's last pair.
  /// The section 5.3 controller latches the pair at the entry into its blended region (near a singular set of
  /// codimension two, where sigma_min is a cone, sigma_min itself has no smooth extension).
  /// Throws BadInput for u, v of the wrong sizes.
  SingularityFactor latched(const Eigen::VectorXd& q, const Eigen::VectorXd& u, const Eigen::VectorXd& v, double eta) const;
  /// sigma_{m-1} - sigma_m at q: the gradient is that of a simple singular value while this is
  /// well above zero (+inf for a one-row task).
  double gap(const Eigen::VectorXd& q) const;

 private:
  SingularityFactors at(const Eigen::VectorXd& q, double eta, const SingularityFactors* previous) const;
  void check(const Eigen::VectorXd& q) const;

  std::string robot_, task_;
  OperationalPoint point_;
  KinematicTree tree_;
  int body_ = -1;
  Eigen::Vector3d p_B_ = Eigen::Vector3d::Zero();
};

/// The numeric model inside `model` (itself, or a part of a CombinedSingularityModel), or null.
const NumericSingularityModel* numericPart(const SingularityModel& model);

/// A model of several others' factors side by side (their names must differ): the closed-form
/// factors of a robot that has them beside the numeric one, so that one model serves any factor
/// name a user asks for. appliesTo: every part applies; constant: the first part's (the closed
/// forms' product formula, which does not include the numeric factor).
class CombinedSingularityModel final : public SingularityModel {
 public:
  /// Throws BadInput for an empty list, a null part or a name two parts share.
  explicit CombinedSingularityModel(std::vector<std::shared_ptr<const SingularityModel>> parts);
  std::string robot() const override { return parts_.front()->robot(); }
  bool appliesTo(const OperationalPoint& point) const override;
  std::string task() const override { return parts_.front()->task(); }
  std::vector<std::string> factorNames() const override;
  SingularityFactors evaluate(const Eigen::VectorXd& q, double eta = 0.05) const override;
  SingularityFactors follow(const Eigen::VectorXd& q, double eta, const SingularityFactors& previous) const override;
  bool analytic() const override;
  const std::vector<std::shared_ptr<const SingularityModel>>& parts() const { return parts_; }

 private:
  SingularityFactors merge(std::vector<SingularityFactors> each) const;
  std::vector<std::shared_ptr<const SingularityModel>> parts_;
};

/// The singularity factors for a robot's operational point: the given closed forms (may be null;
/// kept only if they apply to the point) followed by the numeric factor sigma_min. A task with
/// more rows than the robot has coordinates has no sigma_min: the closed forms, or null. Where
/// the kinematic tree cannot take the description (see NumericSingularityModel), the closed
/// forms alone, or it rethrows Unsupported when there are none.
std::shared_ptr<const SingularityModel> singularityModelFor(const RobotModel& robot, const OperationalPoint& point,
                                                            std::shared_ptr<const SingularityModel> closed_forms);

}  // namespace opspace
