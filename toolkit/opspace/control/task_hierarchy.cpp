#include <opspace/control/task_hierarchy.hpp>
#include <opspace/errors.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <stdexcept>

namespace opspace {

HierarchyResult composeHierarchy(const JointSpaceDynamics& d, const std::vector<HierarchyLevel>& levels,
                                 double tol) {
  const Eigen::Index n = d.A.rows();
  if (d.A.cols() != n || d.b.size() != n || d.g.size() != n) throw BadInput("composeHierarchy: A, b, g sizes");
  const auto llt = d.A.llt();
  if (llt.info() != Eigen::Success) throw BadInput("composeHierarchy: A is not positive definite");
  HierarchyResult out;
  out.tau = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd N = Eigen::MatrixXd::Identity(n, n);  // N_p, acting on joint velocities from the right
  for (const auto& level : levels) {
    const Eigen::Index m = level.J.rows();
    if (level.J.cols() != n || level.Jdot_qdot.size() != m || level.xddot_star.size() != m)
      throw BadInput("composeHierarchy: level '" + level.name + "' has inconsistent sizes");
    level.inverse.validate("composeHierarchy: level '" + level.name + "'");
    if (!level.J.allFinite() || !level.Jdot_qdot.allFinite() || !level.xddot_star.allFinite())
      throw BadInput("composeHierarchy: level '" + level.name + "' has non-finite entries");
    const Eigen::MatrixXd Jp = level.J * N;                       // J_{i|p}
    const Eigen::MatrixXd AinvJpT = llt.solve(Jp.transpose());
    const Eigen::MatrixXd Linv = Jp * AinvJpT;                    // Lambda_{i|p}^-1
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (Linv + Linv.transpose()));
    const Eigen::VectorXd ev = eig.eigenvalues();
    // Relative to the level's own, unprojected J A^-1 J^T: a level that the levels above have
    // used up entirely keeps only round-off here and must come out with rank 0.
    const Eigen::MatrixXd Linv_free = level.J * llt.solve(level.J.transpose());
    const double scale = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (Linv_free + Linv_free.transpose()),
                                                                        Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
    const bool truncated = level.inverse.method == RegularizedInverse::Method::Truncate && level.inverse.parameter > 0;
    const double cut = (truncated ? level.inverse.parameter : tol) * std::max(scale, 0.0);
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(m);
    int rank = 0;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (ev(i) > cut && ev(i) > 0) ++rank;
      inv(i) = level.inverse.invert(ev(i), scale, tol);
    }
    out.rank.push_back(rank);
    const Eigen::MatrixXd Lambda = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
    // What the levels above already do to this task's acceleration.
    const Eigen::VectorXd qddot_so_far = llt.solve(out.tau - d.b - d.g);
    const Eigen::VectorXd F = Lambda * (level.xddot_star - level.Jdot_qdot - level.J * qddot_so_far);
    out.tau += Jp.transpose() * F;
    const Eigen::MatrixXd Jbar = AinvJpT * Lambda;
    N = N * (Eigen::MatrixXd::Identity(n, n) - Jbar * Jp);
  }
  out.N = N;
  return out;
}

}  // namespace opspace
