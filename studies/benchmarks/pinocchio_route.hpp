#pragma once
// The Pinocchio peer of bench_kernel (optional: built only when CMake finds a Pinocchio 3
// install, e.g. -DCMAKE_PREFIX_PATH=/path/to/pinocchio; Pinocchio is not a Debian package and is
// never vendored). Its own translation unit, compiled with NDEBUG so that Pinocchio runs as its
// users build it: it includes no Simbody header (P1 of the platform notes), and talks to the
// benchmark through plain Eigen data.
//
// The model is built from the kernel's compiled joints (revolute about the joint frame's z,
// prismatic along its x, the mass properties of every body welded to it), so both see the same
// tree. One update is Pinocchio's passes (see `lean` below) and the frame Jacobian and classical
// acceleration of the point; the benchmark then applies the kernel's own algebra, as for the
// other peers.

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace opspace::bench {

struct PinocchioJoint {
  int parent = -1;  ///< index in the list; -1 for the base
  bool revolute = true;
  int q = -1;       ///< the coordinate's index in the model's q
  Eigen::Matrix3d R_PF = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_PF = Eigen::Vector3d::Zero();
  double mass = 0;
  Eigen::Vector3d mass_moment = Eigen::Vector3d::Zero();  ///< mass * mass centre, in the moving frame
  Eigen::Matrix3d I_M = Eigen::Matrix3d::Zero();           ///< rotational inertia about the moving frame's origin
};

class PinocchioRoute {
 public:
  /// `body` carries the point `p_M` (in its moving frame). `lean`: CRBA (world convention),
  /// nonLinearEffects and the generalized gravity, Pinocchio's leanest passes for these
  /// outputs; else its fused computeAllTerms (which also computes the centre of mass, its
  /// Jacobian, dJ and the energies).
  PinocchioRoute(const std::vector<PinocchioJoint>& joints, int body, const Eigen::Vector3d& p_M, const Eigen::Vector3d& gravity,
                 bool lean);
  ~PinocchioRoute();
  PinocchioRoute(const PinocchioRoute&) = delete;
  PinocchioRoute& operator=(const PinocchioRoute&) = delete;

  /// A (n x n), J_o = [v; w] of the point in base axes (6 x n), b, g and Jdot_o qdot (6), in the
  /// model's coordinate order.
  void update(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, Eigen::Ref<Eigen::MatrixXd> A,
              Eigen::Ref<Eigen::MatrixXd> J_o, Eigen::Ref<Eigen::VectorXd> b, Eigen::Ref<Eigen::VectorXd> g,
              Eigen::Ref<Eigen::Matrix<double, 6, 1>> Jdot_qdot_o);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool lean_ = true;
};

}  // namespace opspace::bench
