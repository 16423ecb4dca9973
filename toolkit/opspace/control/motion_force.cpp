#include <opspace/control/motion_force.hpp>
#include <opspace/errors.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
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

NullSpaceInverse NullSpaceInverse::parse(const std::string& text) {
  const auto colon = text.find(':');
  const std::string name = text.substr(0, colon), rest = colon == std::string::npos ? "" : text.substr(colon + 1);
  if (colon != std::string::npos && rest.empty()) throw BadInput("null-space inverse '" + text + "': nothing after ':'");
  auto inverseOf = [&](const std::string& inverse_text) {
    try {
      return RegularizedInverse::parse(inverse_text);
    } catch (const BadInput& e) {
      throw BadInput("null-space inverse '" + text + "': " + e.what());
    }
  };
  if (name == "dynamically-consistent") return dynamicallyConsistent(inverseOf(rest.empty() ? "exact" : rest));
  if (name == "kinematic") return {Metric::Kinematic, inverseOf(rest.empty() ? "exact" : rest)};
  if (name == "pseudo-inverse" && rest.empty()) return pseudoInverse();
  if (name == "damped-least-squares") return {Metric::Kinematic, inverseOf(rest.empty() ? "damp:0.01" : "damp:" + rest)};
  throw BadInput("unknown null-space inverse '" + text +
                 "' (expected dynamically-consistent[:inverse], pseudo-inverse, damped-least-squares[:rho] or "
                 "kinematic[:inverse], with inverse exact, truncate[:t] or damp[:rho])");
}

std::string NullSpaceInverse::describe() const {
  using M = RegularizedInverse::Method;
  if (metric == Metric::Dynamic) return isJbar() ? "dynamically-consistent" : "dynamically-consistent:" + inverse.describe();
  if (inverse.method == M::Exact) return "pseudo-inverse";
  if (inverse.method == M::Damp) return "damped-least-squares:" + inverse.describe().substr(5);  // after "damp:"
  return "kinematic:" + inverse.describe();
}

namespace {
// An eigenvalue l of J W^-1 J^T counts as zero when l <= kRankTolerance * l_max: the
// operational-space model's default rank test (OperationalSpaceOptions::relative_tolerance).
constexpr double kRankTolerance = 1e-8;
}  // namespace

Eigen::MatrixXd nullSpaceProjector(const Eigen::MatrixXd& J, const Eigen::MatrixXd& A, const NullSpaceInverse& kind) {
  const Eigen::Index n = J.cols(), m = J.rows();
  kind.inverse.validate("nullSpaceProjector");
  Eigen::MatrixXd WinvJt;  // W^-1 J^T
  if (kind.metric == NullSpaceInverse::Metric::Dynamic) {
    if (A.rows() != n || A.cols() != n) throw BadInput("nullSpaceProjector: A must be n x n");
    const auto llt = A.llt();
    if (llt.info() != Eigen::Success) throw BadInput("nullSpaceProjector: A is not positive definite");
    WinvJt = llt.solve(J.transpose());
  } else {
    WinvJt = J.transpose();
  }
  const Eigen::MatrixXd M = J * WinvJt;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (M + M.transpose()));
  const Eigen::VectorXd& l = eig.eigenvalues();
  const double l_max = m > 0 ? l(m - 1) : 0.0;
  Eigen::VectorXd inv(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    if (kind.inverse.method == RegularizedInverse::Method::Exact && !(l(i) > kRankTolerance * l_max))
      throw Singular("nullSpaceProjector: J W^-1 J^T is rank deficient; the exact " + kind.describe() +
                     " inverse does not exist (use a truncate or damp inverse)");
    inv(i) = kind.inverse.invert(l(i), l_max, kRankTolerance);
  }
  const Eigen::MatrixXd Mreg = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::MatrixXd Jsharp = WinvJt * Mreg;
  return Eigen::MatrixXd::Identity(n, n) - J.transpose() * Jsharp.transpose();
}

}  // namespace opspace
