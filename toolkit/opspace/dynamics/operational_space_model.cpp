#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

#include "detail/small_symmetric_eigenvalues.hpp"

namespace opspace {


namespace {
// The numerical rank of J itself: singular values with (sigma_i / sigma_max)^2 above `threshold`.
// J is used as it is, not scaled: scaling a nearly zero row or column up to unit length would
// turn the very direction a singularity takes away into a regular one (the planar 2R folded at
// q1 = 0, where the x row of J vanishes). J carries no mass, so a mass spread cannot move this
// rank; the units of mixed rows only make it more conservative (the eigenvalue test then
// decides, as before).
int jacobianRank(const Eigen::MatrixXd& J, double threshold) {
  const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
  int rank = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i)
    if (sigma(0) > 0 && (sigma(i) / sigma(0)) * (sigma(i) / sigma(0)) > threshold) ++rank;
  return rank;
}

// From the ascending eigenvalues of Lambda^-1 in out: the rank (eigenvalues above
// relative_tolerance * l_max), `singular` and cond(Lambda^-1). Returns l_max (>= 0).
//
// Scale-aware: a small eigenvalue of Lambda^-1 = J A^-1 J^T has two causes, a Jacobian that
// loses rank and masses spread over many orders of magnitude (A ill-conditioned: a 1e6 kg link
// makes the task direction it moves very heavy, not singular). Only the first is a
// singularity. So where the eigenvalue test finds a deficiency (and Lambda^-1 is still positive
// definite), J itself decides: the rank is the larger of the eigenvalue count and the rank of J,
// with (sigma_i / sigma_max)^2 above sqrt(relative_tolerance). Where that is full, the deficiency
// was the masses', and Lambda comes from the Cholesky factor of Lambda^-1 as anywhere else.
// (Before, a chain whose masses differed by 1e9 was reported `singular` at a regular pose.)
double rankTest(const OperationalSpaceOptions& options, OperationalSpaceModel& out) {
  const Eigen::VectorXd& ev = out.Lambda_inv_eigenvalues;
  const Eigen::Index m = ev.size();
  const double l_max = std::max(ev(m - 1), 0.0), l_min = ev(0);
  const double threshold = options.relative_tolerance * l_max;
  out.rank = 0;
  for (Eigen::Index i = 0; i < m; ++i)
    if (ev(i) > threshold) ++out.rank;
  out.singular = out.rank < m || l_max <= 0.0;
  if (out.singular && l_max > 0.0) {
    const int kinematic = jacobianRank(out.task.J, std::sqrt(options.relative_tolerance));
    // With l_min <= 0, Lambda^-1 is singular to round-off whatever J says: the rank stays below m.
    out.rank = std::max(out.rank, l_min > 0.0 ? kinematic : std::min(kinematic, static_cast<int>(m) - 1));
    out.singular = out.rank < m;
  }
  out.cond_Lambda_inv = l_min > 0 ? l_max / l_min : std::numeric_limits<double>::infinity();
  return l_max;
}
// det(J J^T) in fixed-capacity storage (m <= 6 rows): no heap allocation.
double determinantOfJJT(const Eigen::MatrixXd& J) {
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6>;
  if (J.rows() > 6) return (J * J.transpose()).determinant();
  const Eigen::Index m = J.rows();
  Small JJT(m, m);
  JJT.noalias() = J * J.transpose();
  // J J^T is symmetric positive semi-definite: its determinant is the product of the squared
  // Cholesky pivots. A pivot at or below zero (rank lost to round-off) goes to partial-pivot LU,
  // which returns the signed round-off value the report has always given there.
  Small L = JJT;
  double det = 1;
  for (Eigen::Index k = 0; k < m; ++k) {
    double pivot = L(k, k);
    for (Eigen::Index j = 0; j < k; ++j) pivot -= L(k, j) * L(k, j);
    if (!(pivot > 0)) return JJT.determinant();
    det *= pivot;
    const double inv = 1.0 / std::sqrt(pivot);
    L(k, k) = pivot * inv;
    for (Eigen::Index i = k + 1; i < m; ++i) {
      double v = L(i, k);
      for (Eigen::Index j = 0; j < k; ++j) v -= L(i, j) * L(k, j);
      L(i, k) = v * inv;
    }
  }
  return det;
}

// Copies `from` into an optional matrix, reusing its storage when it has the size.
template <typename Dense, typename From>
void assignInto(std::optional<Dense>& to, const From& from) {
  if (!to) to.emplace(from.rows(), from.cols());
  to->resize(from.rows(), from.cols());
  *to = from;
}
}  // namespace

void computeOperationalSpaceModel(const RobotModel& model, const SimTK::State& state,
                                  const OperationalPoint& point,
                                  const OperationalSpaceOptions& options,
                                  OperationalSpaceModel& out) {
  computeJointSpaceDynamics(model, state, out.joint);
  computeTaskKinematics(model, state, point, out.task);
  completeOperationalSpaceModel(model.name(), options, out);
}

void completeOperationalSpaceModel(const std::string& model_name, const OperationalSpaceOptions& options,
                                   OperationalSpaceModel& out) {
  const Eigen::MatrixXd& A = out.joint.A;
  const Eigen::MatrixXd& J = out.task.J;
  const int m = static_cast<int>(J.rows());
  const int n = static_cast<int>(J.cols());

  const Eigen::LLT<Eigen::MatrixXd> A_llt(A);
  if (A_llt.info() != Eigen::Success)
    throw Singular("the joint-space inertia A of '" + model_name +
                             "' is not positive definite (is a moving link massless?)");

  // eq. (17): Lambda^-1 = J A^-1 J^T, formed from A^-1 J^T so it is reused by eq. (21).
  const Eigen::MatrixXd Ainv_JT = A_llt.solve(J.transpose());
  out.Lambda_inv = J * Ainv_JT;
  out.Lambda_inv = 0.5 * (out.Lambda_inv + out.Lambda_inv.transpose()).eval();

  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(out.Lambda_inv);
  out.Lambda_inv_eigenvalues = eig.eigenvalues();
  const double l_max = rankTest(options, out);
  out.det_JJT = (J * J.transpose()).determinant();

  out.Lambda.reset();
  out.Lambda_eigenvalues.reset();
  out.Jbar.reset();
  out.N_T.reset();
  out.mu.reset();
  out.p.reset();

  Eigen::MatrixXd Lambda;
  if (!out.singular) {
    const Eigen::LLT<Eigen::MatrixXd> L_llt(out.Lambda_inv);
    if (L_llt.info() == Eigen::Success) {
      Lambda = L_llt.solve(Eigen::MatrixXd::Identity(m, m));
    } else {
      out.singular = true;  // positive eigenvalues but Cholesky failed: treat as singular
    }
  }
  if (out.singular) {
    if (options.inverse.method == RegularizedInverse::Method::Exact || l_max <= 0.0) return;
    const Eigen::MatrixXd& V = eig.eigenvectors();
    Eigen::VectorXd d(m);
    for (int i = 0; i < m; ++i) d(i) = options.inverse.invert(out.Lambda_inv_eigenvalues(i), l_max, options.relative_tolerance);
    Lambda = V * d.asDiagonal() * V.transpose();
  }
  Lambda = 0.5 * (Lambda + Lambda.transpose()).eval();

  out.Lambda_eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                               Lambda, Eigen::EigenvaluesOnly)
                               .eigenvalues();
  // eq. (21): the dynamically consistent generalized inverse.
  Eigen::MatrixXd Jbar = Ainv_JT * Lambda;
  // eq. (26): N^T = I - J^T Jbar^T.
  out.N_T = Eigen::MatrixXd::Identity(n, n) - J.transpose() * Jbar.transpose();
  // eq. (23) and (24).
  out.mu = Jbar.transpose() * out.joint.b - Lambda * out.task.Jdot_qdot;
  out.p = Jbar.transpose() * out.joint.g;
  out.Jbar = std::move(Jbar);
  out.Lambda = std::move(Lambda);
}

void reportFactoredOperationalSpaceModel(const std::string& model_name, const OperationalSpaceOptions& options,
                                         const Eigen::Ref<const Eigen::MatrixXd>& Lambda,
                                         const Eigen::Ref<const Eigen::MatrixXd>& Jbar,
                                         const Eigen::Ref<const Eigen::MatrixXd>& N_T,
                                         const Eigen::Ref<const Eigen::VectorXd>& mu,
                                         const Eigen::Ref<const Eigen::VectorXd>& p, OperationalSpaceModel& out) {
  const Eigen::MatrixXd& J = out.task.J;
  const int m = static_cast<int>(J.rows());
  // Allocation-free once `out` has its sizes (#21): the spectrum by the fixed-size solver
  // (detail/small_symmetric_eigenvalues), det(J J^T) in fixed-capacity storage, and every copy
  // into storage that is already there.
  out.Lambda_inv_eigenvalues.resize(m);
  if (m > detail::kSmallSymmetricMax ||
      !detail::smallSymmetricEigenvalues(out.Lambda_inv.data(), static_cast<int>(out.Lambda_inv.rows()), m,
                                         out.Lambda_inv_eigenvalues.data()))
    out.Lambda_inv_eigenvalues =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(out.Lambda_inv, Eigen::EigenvaluesOnly).eigenvalues();
  rankTest(options, out);
  if (out.singular) {  // the eigen-based policies (truncate, damp) need the eigenvectors
    completeOperationalSpaceModel(model_name, options, out);
    return;
  }
  out.det_JJT = determinantOfJJT(J);
  assignInto(out.Lambda, 0.5 * (Lambda + Lambda.transpose()));
  if (!out.Lambda_eigenvalues) out.Lambda_eigenvalues.emplace(m);
  out.Lambda_eigenvalues->resize(m);
  for (int i = 0; i < m; ++i) (*out.Lambda_eigenvalues)(i) = 1.0 / out.Lambda_inv_eigenvalues(m - 1 - i);
  assignInto(out.Jbar, Jbar);
  assignInto(out.N_T, N_T);
  assignInto(out.mu, mu);
  assignInto(out.p, p);
}

}  // namespace opspace
