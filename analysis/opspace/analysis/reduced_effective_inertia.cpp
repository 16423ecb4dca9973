#include <opspace/analysis/reduced_effective_inertia.hpp>
#include <opspace/errors.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace opspace {

namespace {
Eigen::MatrixXd rows(const Eigen::MatrixXd& M, const std::vector<int>& r) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(r.size()), M.cols());
  for (size_t i = 0; i < r.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = M.row(r[i]);
  return out;
}
Eigen::MatrixXd cols(const Eigen::MatrixXd& M, const std::vector<int>& c) {
  Eigen::MatrixXd out(M.rows(), static_cast<Eigen::Index>(c.size()));
  for (size_t i = 0; i < c.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = M.col(c[i]);
  return out;
}
Eigen::VectorXd ascending(const Eigen::MatrixXd& S) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly).eigenvalues();
}
}  // namespace

ReducedInertiaCheck checkReducedInertia(const Eigen::MatrixXd& A, const Eigen::MatrixXd& J,
                                        const std::vector<int>& macro, const std::vector<int>& mini) {
  const Eigen::Index n = A.rows(), m = J.rows();
  if (A.cols() != n || J.cols() != n || m == 0) throw BadInput("checkReducedInertia: A is n x n, J is m x n");
  if (!A.allFinite() || !J.allFinite()) throw BadInput("checkReducedInertia: non-finite A or J");
  std::vector<int> all(macro);
  all.insert(all.end(), mini.begin(), mini.end());
  std::sort(all.begin(), all.end());
  if (macro.empty() || mini.empty() || static_cast<Eigen::Index>(all.size()) != n ||
      std::adjacent_find(all.begin(), all.end()) != all.end() || all.front() != 0 || all.back() != n - 1)
    throw BadInput("checkReducedInertia: the macro and mini indices must partition 0..n-1, both non-empty");
  const auto llt = A.llt();
  if (llt.info() != Eigen::Success) throw BadInput("checkReducedInertia: A is not positive definite");

  const Eigen::MatrixXd A_MM = cols(rows(A, macro), macro), A_Mm = cols(rows(A, macro), mini);
  const Eigen::MatrixXd A_mm = cols(rows(A, mini), mini);
  const Eigen::MatrixXd J_M = cols(J, macro), J_m = cols(J, mini);
  const auto llt_mm = A_mm.llt(), llt_MM = A_MM.llt();

  ReducedInertiaCheck c;
  c.Lambda_inv = J * llt.solve(J.transpose());
  c.Lambda_mini_inv = J_m * llt_mm.solve(J_m.transpose());
  c.Lambda_macro_inv = J_M * llt_MM.solve(J_M.transpose());
  const Eigen::MatrixXd Jt_M = J_M - J_m * llt_mm.solve(A_Mm.transpose());
  const Eigen::MatrixXd S = A_MM - A_Mm * llt_mm.solve(A_Mm.transpose());
  const Eigen::MatrixXd closed = Jt_M * S.llt().solve(Jt_M.transpose());
  const Eigen::MatrixXd D = c.Lambda_inv - c.Lambda_mini_inv;
  c.closed_form_residual = (D - closed).cwiseAbs().maxCoeff();
  c.free_mini_jacobian_norm = Jt_M.cwiseAbs().maxCoeff();
  c.loewner_min = ascending(D).minCoeff();
  c.mu = ascending(c.Lambda_inv);
  c.mu_mini = ascending(c.Lambda_mini_inv);
  const double scale = std::max(c.mu.maxCoeff(), c.mu_mini.maxCoeff());
  // Round-off of a symmetric eigenvalue of J A^-1 J^T: a multiple of eps cond(A) |Lambda^-1|.
  const Eigen::VectorXd evA = ascending(A);
  const double condA = evA(n - 1) / evA(0);
  constexpr double eps = std::numeric_limits<double>::epsilon();
  c.tolerance = 64.0 * static_cast<double>(n) * eps * condA * scale;
  c.mini_singular = c.mu_mini(0) <= c.tolerance;
  c.relative_margin.resize(m);
  c.worst_margin = std::numeric_limits<double>::infinity();
  bool ordered = true;
  for (Eigen::Index i = 0; i < m; ++i) {
    // Ascending mu index i is the (i+1)-th largest eigenvalue of Lambda.
    c.relative_margin(i) = c.mu(i) > 0 ? 1.0 - std::max(c.mu_mini(i), 0.0) / c.mu(i) : 0.0;
    if (c.relative_margin(i) < c.worst_margin) {
      c.worst_margin = c.relative_margin(i);
      c.worst_k = static_cast<int>(i) + 1;
    }
    ordered = ordered && c.mu(i) >= c.mu_mini(i) - c.tolerance;
  }
  c.holds = ordered && c.loewner_min >= -c.tolerance;
  return c;
}

double effectiveMass(const Eigen::MatrixXd& Lambda_inv, const Eigen::VectorXd& u) {
  if (u.size() != Lambda_inv.rows()) throw BadInput("effectiveMass: direction size");
  const double d = u.dot(Lambda_inv * u) / u.squaredNorm();
  return d > 0 ? 1.0 / d : std::numeric_limits<double>::infinity();
}

int smallestDistalSpanningSet(const Eigen::MatrixXd& J, double tol) {
  const Eigen::Index m = J.rows(), n = J.cols();
  const double smax = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues()(0);
  for (Eigen::Index k = n - m; k >= 0; --k) {
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(J.rightCols(n - k)).singularValues();
    if (sv.size() >= m && sv(m - 1) > tol * smax) return static_cast<int>(k);
  }
  return -1;
}

}  // namespace opspace
