#include <opspace/dynamics/singularity_measures.hpp>
#include <opspace/errors.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "detail/small_singular_values.hpp"

namespace opspace {

JacobianSvd analyzeJacobian(const Eigen::MatrixXd& J, double tol) {
  if (J.rows() == 0 || J.rows() > J.cols()) throw BadInput("analyzeJacobian: need 0 < m <= n");
  if (!J.allFinite()) throw BadInput("analyzeJacobian: non-finite Jacobian");
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU | Eigen::ComputeThinV);
  JacobianSvd out;
  out.sigma = svd.singularValues();
  out.U = svd.matrixU();
  out.V = svd.matrixV();
  out.measure = J.rows() == J.cols() ? J.determinant() : (J * J.transpose()).determinant();
  const double smax = out.sigma(0), smin = out.sigma(out.sigma.size() - 1);
  out.condition = smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < out.sigma.size(); ++i) out.rank += out.sigma(i) > tol * smax ? 1 : 0;
  return out;
}

JacobianSvd analyzeJacobianValues(const Eigen::MatrixXd& J, double tol) {
  if (J.rows() == 0 || J.rows() > J.cols()) throw BadInput("analyzeJacobian: need 0 < m <= n");
  if (!J.allFinite()) throw BadInput("analyzeJacobian: non-finite Jacobian");
  const int m = static_cast<int>(J.rows()), n = static_cast<int>(J.cols());
  JacobianSvd out;
  out.sigma.resize(m);
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, detail::kSmallSingularRowsMax,
                              detail::kSmallSingularRowsMax>;
  if (m <= detail::kSmallSingularRowsMax && n <= detail::kSmallSingularColsMax &&
      detail::smallSingularValues(J.data(), m, m, n, out.sigma.data())) {
    // The same measure as analyzeJacobian (partial-pivot LU of J or of J J^T), in fixed storage.
    if (m == n) {
      out.measure = Small(J).determinant();
    } else {
      Small JJT(m, m);
      JJT.noalias() = J * J.transpose();
      out.measure = JJT.determinant();
    }
  } else {
    out.sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
    out.measure = m == n ? J.determinant() : (J * J.transpose()).determinant();
  }
  const double smax = out.sigma(0), smin = out.sigma(m - 1);
  out.condition = smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
  for (int i = 0; i < m; ++i) out.rank += out.sigma(i) > tol * smax ? 1 : 0;
  return out;
}

namespace {
SingularityFactor pick(const SingularityFactors& all, const std::string& name, const std::string& robot) {
  std::string names;
  for (const auto& f : all.factors) {
    if (f.name == name) return f;
    names += (names.empty() ? "" : ", ") + f.name;
  }
  throw BadInput("robot '" + robot + "' has no singularity factor '" + name + "' (it has " + names + ")");
}
}  // namespace

SingularityFactor SingularityModel::factor(const std::string& name, const Eigen::VectorXd& q, double eta) const {
  return pick(evaluate(q, eta), name, robot());
}

SingularityFactor SingularityModel::followFactor(const std::string& name, const Eigen::VectorXd& q, double eta,
                                                 const SingularityFactors& previous) const {
  return pick(follow(q, eta, previous), name, robot());
}

}  // namespace opspace
