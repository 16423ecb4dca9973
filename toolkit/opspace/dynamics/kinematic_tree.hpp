#pragma once
// The kinematic tree of a RobotModel compiled into flat data: the compile stage of the lean
// operational-space kernel (operational_space_kernel.hpp), read from the Simbody system itself
// (its mobilizers' inboard and outboard frames and its bodies' mass properties), so it is the
// same model. Besides, plain dynamic-size reference recursions over the tree, kept as a second
// route in the tests (test_opspace KinematicTree.*): forward kinematics, the basic Jacobian of
// a point, A from the body Jacobians and by CRBA, g, b and Jdot qdot (a recursive velocity and
// acceleration pass). These allocate; the kernel does not.

#include <Eigen/Core>
#include <string>
#include <vector>

#include <opspace/model/robot_model.hpp>

namespace opspace {

struct TreeBody {
  enum class Kind { Revolute, Prismatic, Weld };
  Kind kind = Kind::Weld;
  int parent = -1;                ///< index into the body list; -1: the base
  int q = -1;                     ///< independent coordinate; -1 for a weld
  Eigen::Matrix3d R_PF = Eigen::Matrix3d::Identity();  ///< joint frame F in the parent body
  Eigen::Vector3d p_PF = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_MB = Eigen::Matrix3d::Identity();  ///< the body in the joint's moving frame M
  Eigen::Vector3d p_MB = Eigen::Vector3d::Zero();
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       ///< in the body frame
  Eigen::Matrix3d I_com = Eigen::Matrix3d::Zero();     ///< about the mass centre, body frame
};

class KinematicTree {
 public:
  /// Throws std::invalid_argument for mimic joints and for joints other than revolute,
  /// continuous, prismatic and (welded) fixed.
  static KinematicTree compile(const RobotModel& model);

  int nq() const { return nq_; }
  const std::vector<TreeBody>& bodies() const { return bodies_; }
  /// The body index of a URDF link, and the link frame's pose in that body.
  int body(const std::string& link, Eigen::Matrix3d* R_BL = nullptr, Eigen::Vector3d* p_BL = nullptr) const;

  struct Pose {
    std::vector<Eigen::Matrix3d> R;   ///< each body's orientation in the base
    std::vector<Eigen::Vector3d> p;   ///< each body's origin in the base
    std::vector<Eigen::Vector3d> axis, origin;  ///< each joint's axis and a point on it, base frame
  };
  void forwardKinematics(const Eigen::VectorXd& q, Pose& pose) const;
  /// 6 x nq basic Jacobian [v; w] (base frame) of the point p_B fixed in body b.
  void jacobian(const Pose& pose, int b, const Eigen::Vector3d& p_B, Eigen::MatrixXd& J) const;
  /// The partial derivatives dJ/dq_k (k = 0..nq-1, each 6 x nq) of jacobian(pose, b, p_B), in
  /// closed form: for joints i and k on the point's path, with axes a, points o on the axes and
  /// r_i = P - o_i, a revolute k that carries joint i turns a_i and r_i (d a_i = a_k x a_i,
  /// d r_i = a_k x r_i); a joint k beyond i (or i itself) moves only P (d r_i = J_v,k).
  void jacobianDerivatives(const Pose& pose, int b, const Eigen::Vector3d& p_B, std::vector<Eigen::MatrixXd>& dJ) const;
  /// A = sum over bodies of J_v^T m J_v + J_w^T I J_w at the mass centres.
  void massMatrix(const Pose& pose, Eigen::MatrixXd& A) const;
  /// A by the composite-rigid-body algorithm, in Plucker coordinates about the base origin
  /// (motion [w; v_O], each joint's axis s = [a; o x a] or [0; a]; composite inertias summed
  /// tip to base, A_ij = s_j^T Ic_i s_i for j on i's path). O(n) inertias and O(n d) products.
  void massMatrixCrba(const Pose& pose, Eigen::MatrixXd& A) const;
  /// g = -sum over bodies of J_v(com)^T m gravity: the torque that holds the arm still.
  void gravity(const Pose& pose, Eigen::VectorXd& g) const;

  /// The velocity-dependent motion at qddot = 0, base frame: each body's angular velocity and
  /// acceleration, and its origin's velocity and acceleration (one recursive pass).
  struct Motion {
    std::vector<Eigen::Vector3d> w, alpha, v, a;
  };
  void motion(const Pose& pose, const Eigen::VectorXd& qdot, Motion& m) const;
  /// b = sum over bodies of J_v(com)^T m a_com + J_w^T (I alpha + w x I w), with the
  /// accelerations of `motion` (qddot = 0): the Newton-Euler equations in Jacobian form.
  void coriolis(const Pose& pose, const Motion& m, Eigen::VectorXd& b) const;
  /// Jdot qdot [v; w] (base frame) of the point p_B fixed in body b.
  Eigen::Matrix<double, 6, 1> jdotQdot(const Pose& pose, const Motion& m, int b, const Eigen::Vector3d& p_B) const;

 private:
  std::vector<TreeBody> bodies_;
  std::vector<int> simbody_index_;  ///< body -> MobilizedBodyIndex
  std::vector<std::pair<std::string, LinkFrame>> links_;
  Eigen::Vector3d gravity_ = Eigen::Vector3d(0, 0, -9.81);
  int nq_ = 0;
};

}  // namespace opspace
