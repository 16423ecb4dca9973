#include <opspace/control/motion_force.hpp>
#include <opspace/errors.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace opspace {

GeneralizedSelection::GeneralizedSelection(const std::array<bool, 6>& motion, const Eigen::Matrix3d& R_BS) {
  if (!R_BS.allFinite() || !(R_BS.transpose() * R_BS).isIdentity(1e-9) || R_BS.determinant() < 0)
    throw BadInput("selection frame: R_BS is not a rotation matrix");
  Eigen::Matrix3d sf = Eigen::Matrix3d::Zero(), sm = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) {
    sf(i, i) = motion[static_cast<size_t>(i)] ? 1.0 : 0.0;
    sm(i, i) = motion[static_cast<size_t>(i + 3)] ? 1.0 : 0.0;
  }
  omega_.setZero();
  omega_.topLeftCorner<3, 3>() = R_BS * sf * R_BS.transpose();
  omega_.bottomRightCorner<3, 3>() = R_BS * sm * R_BS.transpose();
  omega_bar_ = Eigen::Matrix<double, 6, 6>::Identity() - omega_;
  force_dim_ = 0;
  for (bool m : motion) force_dim_ += m ? 0 : 1;
}

GeneralizedSelection GeneralizedSelection::parse(const std::string& force_axes, const Eigen::Matrix3d& R_BS) {
  std::array<bool, 6> motion{true, true, true, true, true, true};
  if (force_axes == "all-motion" || force_axes.empty()) return GeneralizedSelection(motion, R_BS);
  static const char* names[] = {"fx", "fy", "fz", "mx", "my", "mz"};
  std::stringstream ss(force_axes);
  for (std::string tok; std::getline(ss, tok, ',');) {
    int found = -1;
    for (int i = 0; i < 6; ++i)
      if (tok == names[i]) found = i;
    if (found < 0)
      throw BadInput("force axes: unknown axis '" + tok + "' (expected fx, fy, fz, mx, my, mz or all-motion)");
    if (!motion[static_cast<size_t>(found)]) throw BadInput("force axes: '" + tok + "' is given twice");
    motion[static_cast<size_t>(found)] = false;
  }
  return GeneralizedSelection(motion, R_BS);
}

Eigen::Matrix<double, 6, 1> composeMotionForce(const TaskDynamicsEstimate& est, const GeneralizedSelection& sel,
                                               const Eigen::Matrix<double, 6, 1>& F_motion_star,
                                               const Eigen::Matrix<double, 6, 1>& F_force_star,
                                               const Eigen::Matrix<double, 6, 1>& F_desired) {
  if (!est.Lambda.allFinite() || !est.mu.allFinite() || !est.p.allFinite() || !F_motion_star.allFinite() ||
      !F_force_star.allFinite() || !F_desired.allFinite())
    throw BadInput("composeMotionForce: non-finite input");
  const Eigen::Matrix<double, 6, 1> F_motion = est.Lambda * (sel.omega() * F_motion_star) + est.mu + est.p;
  const Eigen::Matrix<double, 6, 1> F_force = est.Lambda * (sel.omegaBar() * F_force_star) + sel.omegaBar() * F_desired;
  return F_motion + F_force;
}

const char* toString(NullSpaceInverse k) {
  switch (k) {
    case NullSpaceInverse::DynamicallyConsistent: return "dynamically-consistent";
    case NullSpaceInverse::PseudoInverse: return "pseudo-inverse";
    case NullSpaceInverse::DampedLeastSquares: return "damped-least-squares";
  }
  return "?";
}

NullSpaceInverse parseNullSpaceInverse(const std::string& text) {
  for (auto k : {NullSpaceInverse::DynamicallyConsistent, NullSpaceInverse::PseudoInverse,
                 NullSpaceInverse::DampedLeastSquares})
    if (text == toString(k)) return k;
  throw BadInput("unknown null-space inverse '" + text +
                              "' (expected dynamically-consistent, pseudo-inverse or damped-least-squares)");
}

Eigen::MatrixXd nullSpaceProjector(const Eigen::MatrixXd& J, const Eigen::MatrixXd& A, NullSpaceInverse kind, double rho) {
  const Eigen::Index n = J.cols(), m = J.rows();
  Eigen::MatrixXd Jsharp;
  switch (kind) {
    case NullSpaceInverse::DynamicallyConsistent: {
      if (A.rows() != n || A.cols() != n) throw BadInput("nullSpaceProjector: A must be n x n");
      const auto llt = A.llt();
      if (llt.info() != Eigen::Success) throw BadInput("nullSpaceProjector: A is not positive definite");
      const Eigen::MatrixXd AinvJt = llt.solve(J.transpose());
      Jsharp = AinvJt * (J * AinvJt).inverse();
      break;
    }
    case NullSpaceInverse::PseudoInverse: Jsharp = J.transpose() * (J * J.transpose()).inverse(); break;
    case NullSpaceInverse::DampedLeastSquares:
      if (!(rho > 0) || !std::isfinite(rho)) throw BadInput("nullSpaceProjector: damping must be positive");
      Jsharp = J.transpose() * (J * J.transpose() + rho * rho * Eigen::MatrixXd::Identity(m, m)).inverse();
      break;
  }
  return Eigen::MatrixXd::Identity(n, n) - J.transpose() * Jsharp.transpose();
}

}  // namespace opspace
