#pragma once
// An independent implementation of the rigid-body quantities, written for the tests only.
// It shares nothing with toolkit/ but urdfdom's parser: its own tree (fixed joints kept as
// zero-DOF joints, never merged), classical Newton-Euler recursions in the world frame
// (Luh-Walker-Paul RNEA) for b and g, the composite energy sum for A (sum of J^T M J over the
// links), geometric Jacobians, and an acceleration recursion for Jdot qdot.
// Supports revolute, continuous, prismatic, fixed and mimic joints on a fixed base.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace opspace::test {

class ReferenceDynamics {
 public:
  explicit ReferenceDynamics(const std::string& urdf_xml,
                             const Eigen::Vector3d& gravity = {0, 0, -9.81});

  int nq() const { return n_ind_; }

  /// Joint torques of eq. (1): A qdd + b + g for the given motion (classical RNEA).
  Eigen::VectorXd inverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                  const Eigen::VectorXd& qdd, bool with_gravity) const;
  /// A = sum_i m_i Jc_i^T Jc_i + Jw_i^T I_i Jw_i (energy route, not RNEA).
  Eigen::MatrixXd massMatrix(const Eigen::VectorXd& q) const;
  /// 6 x n basic Jacobian [v; w] of a point p_L on `link`, base frame.
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& q, const std::string& link,
                           const Eigen::Vector3d& p_L) const;
  /// [a; alpha] of the point with qdd = 0 (= Jdot qdot).
  Eigen::VectorXd jacobianBias(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                               const std::string& link, const Eigen::Vector3d& p_L) const;
  /// Position of the point in the base frame.
  Eigen::Vector3d position(const Eigen::VectorXd& q, const std::string& link,
                           const Eigen::Vector3d& p_L) const;
  Eigen::Matrix3d rotation(const Eigen::VectorXd& q, const std::string& link) const;

 private:
  enum Kind { kRevolute, kPrismatic, kFixed };
  struct Body {
    std::string name;
    int parent = -1;        // index into bodies_, -1 for the root
    Kind kind = kFixed;
    Eigen::Matrix4d X_PJ;   // joint frame in the parent link frame
    Eigen::Vector3d axis;   // unit, joint frame
    int coord = -1;         // index into the full movable-joint vector
    double mass = 0;
    Eigen::Vector3d com;    // link frame
    Eigen::Matrix3d I_c;    // central inertia, link axes
  };
  struct Kinematics {
    std::vector<Eigen::Matrix4d> T;  // link frame in world
    std::vector<Eigen::Vector3d> z;  // joint axis in world
    std::vector<Eigen::Vector3d> w, dw, v, a;  // link origin velocity/acceleration
  };
  Eigen::VectorXd full(const Eigen::VectorXd& x, bool positions) const;
  Kinematics kinematics(const Eigen::VectorXd& q_full, const Eigen::VectorXd& qd_full,
                        const Eigen::VectorXd& qdd_full, const Eigen::Vector3d& a0) const;
  int bodyIndex(const std::string& link) const;
  bool isAncestor(int joint_body, int body) const;

  std::vector<Body> bodies_;  // topological order
  int n_full_ = 0, n_ind_ = 0;
  Eigen::MatrixXd S_;         // full = S ind (+ offsets for positions)
  Eigen::VectorXd offset_;
  Eigen::Vector3d gravity_;
};

}  // namespace opspace::test
