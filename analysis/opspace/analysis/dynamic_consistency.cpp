#include <opspace/analysis/dynamic_consistency.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace opspace {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

double sigmaMax(const Eigen::MatrixXd& M) { return Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues()(0); }
double sigmaMin(const Eigen::MatrixXd& M) {
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues();
  return s(s.size() - 1);
}

}  // namespace

bool DynamicConsistencyReport::passed() const {
  if (!(generalized_inverse <= tolerance && eq20 <= tolerance && minimum_energy <= energy_tolerance)) return false;
  for (const auto& u : uniqueness)
    if (!(u.eq20_residual >= 0.5 * uniqueness_slope * u.distance)) return false;
  return true;
}

DynamicConsistencyReport checkDynamicConsistency(const OperationalSpaceModel& osm,
                                                 const DynamicConsistencyOptions& options) {
  if (!osm.Lambda || !osm.Jbar) throw std::logic_error("checkDynamicConsistency: the model is singular (no Lambda)");
  const Eigen::MatrixXd& A = osm.joint.A;
  const Eigen::MatrixXd& J = osm.task.J;
  const Eigen::MatrixXd& Jbar = *osm.Jbar;
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(J.rows());
  DynamicConsistencyReport r;
  r.n = n;
  r.m = m;
  const Eigen::VectorXd sA = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
  r.cond_A = sA(0) / sA(n - 1);
  r.cond_Lambda_inv = osm.cond_Lambda_inv;
  // A^-1 by LU here (opspace factorizes A with Cholesky), and J A^-1 = (A^-1 J^T)^T.
  const auto lu = A.partialPivLu();
  const Eigen::MatrixXd JAinv = lu.solve(J.transpose()).transpose();
  const double norm_JAinv = sigmaMax(JAinv);
  const Eigen::MatrixXd I_n = Eigen::MatrixXd::Identity(n, n), I_m = Eigen::MatrixXd::Identity(m, m);
  auto eq20 = [&](const Eigen::MatrixXd& Jsharp) {
    return sigmaMax(JAinv * (I_n - J.transpose() * Jsharp.transpose())) / norm_JAinv;
  };
  r.tolerance = 64.0 * n * kEps * r.cond_Lambda_inv;
  r.energy_tolerance = r.tolerance * r.cond_A;

  r.generalized_inverse = (J * Jbar - I_m).cwiseAbs().maxCoeff();
  r.eq20 = eq20(Jbar);

  // The usual alternatives.
  const Eigen::MatrixXd JJt = J * J.transpose();
  r.eq20_pseudo_inverse = eq20(J.transpose() * JJt.inverse());
  r.damping = options.dls_damping * sigmaMax(J);
  r.eq20_damped = eq20(J.transpose() * (JJt + r.damping * r.damping * I_m).inverse());

  // Minimum kinetic energy: min 1/2 dq^T A dq s.t. J dq = dx, by the KKT system.
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd dx(m);
  for (int i = 0; i < m; ++i) dx(i) = normal(rng);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = A;
  K.topRightCorner(n, m) = J.transpose();
  K.bottomLeftCorner(m, n) = J;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
  rhs.tail(m) = dx;
  const Eigen::VectorXd dq_kkt = K.fullPivLu().solve(rhs).head(n);
  const Eigen::VectorXd dq_bar = Jbar * dx;
  r.minimum_energy = (dq_bar - dq_kkt).norm() / std::max(dq_kkt.norm(), std::numeric_limits<double>::min());

  // Uniqueness: every generalized inverse is Jbar + (I - Jbar J) Y.
  if (n > m) {
    const Eigen::MatrixXd P = I_n - Jbar * J;
    // ||J A^-1 (I - J^T J#^T)|| = ||Lambda^-1 (J# - Jbar)^T|| >= sigma_min(Lambda^-1) ||J# - Jbar||.
    r.uniqueness_slope = sigmaMin(osm.Lambda_inv) / norm_JAinv;
    for (int k = 0; k < options.uniqueness_samples; ++k) {
      Eigen::MatrixXd Y(n, m);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < m; ++j) Y(i, j) = normal(rng);
      // Distances spread over six decades, 1e-6 .. 1 (relative to ||Jbar||).
      const double scale = sigmaMax(Jbar) * std::pow(10.0, -6.0 + 6.0 * k / std::max(1, options.uniqueness_samples - 1));
      const Eigen::MatrixXd D = P * Y;
      const double d0 = sigmaMax(D);
      if (d0 == 0) continue;
      const Eigen::MatrixXd Jsharp = Jbar + (scale / d0) * D;
      // A sanity check of the construction, relative to the sizes involved (ill-conditioned
      // configurations make ||Jbar|| large, and the round-off of J J# with it).
      if ((J * Jsharp - I_m).cwiseAbs().maxCoeff() > 1e-8 * std::max(1.0, sigmaMax(J) * sigmaMax(Jsharp)))
        throw std::logic_error("checkDynamicConsistency: constructed J# is not a generalized inverse");
      r.uniqueness.push_back({sigmaMax(Jsharp - Jbar), eq20(Jsharp)});
    }
  }
  return r;
}

}  // namespace opspace
