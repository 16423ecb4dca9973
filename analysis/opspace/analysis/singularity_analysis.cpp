#include <opspace/analysis/singularity_analysis.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <limits>

namespace opspace {

SingularInertia singularInertia(const OperationalSpaceModel& osm, double tol) {
  const JacobianSvd svd = analyzeJacobian(osm.task.J, tol);
  const Eigen::Index m = osm.task.J.rows();
  SingularInertia out;
  out.rank = svd.rank;
  out.sigma_min = svd.sigma(svd.sigma.size() - 1);
  out.singular_direction = svd.U.col(m - 1);
  const double uLu = out.singular_direction.dot(osm.Lambda_inv * out.singular_direction);
  out.m_singular = uLu > 0 ? 1.0 / uLu : std::numeric_limits<double>::infinity();
  if (m > 1) {
    const Eigen::MatrixXd Up = svd.U.leftCols(m - 1);
    const Eigen::MatrixXd Lperp_inv = Up.transpose() * osm.Lambda_inv * Up;
    const Eigen::MatrixXd Lperp = Lperp_inv.inverse();
    out.lambda_perp_eigenvalues =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (Lperp + Lperp.transpose()), Eigen::EigenvaluesOnly).eigenvalues();
  }
  return out;
}

}  // namespace opspace
