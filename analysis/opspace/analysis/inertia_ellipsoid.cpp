#include <opspace/analysis/inertia_ellipsoid.hpp>

#include <Eigen/Eigenvalues>
#include <limits>

#include <opspace/errors.hpp>

namespace opspace {

std::vector<int> forceRows(const TaskSelection& task, std::vector<int>* axes) {
  std::vector<int> rows;
  for (int r = 0; r < task.size(); ++r)
    if (task.rows[static_cast<size_t>(r)] < 3) {
      rows.push_back(r);
      if (axes) axes->push_back(task.rows[static_cast<size_t>(r)]);
    }
  return rows;
}

InertiaEllipsoid translationalInertiaEllipsoid(const OperationalSpaceModel& osm, const TaskSelection& task) {
  InertiaEllipsoid e;
  e.rows = forceRows(task, &e.axes);
  const Eigen::Index d = static_cast<Eigen::Index>(e.rows.size());
  if (d == 0) throw BadInput("inertia ellipsoid: the task " + task.describe() + " has no force rows");
  // At most 3 x 3: fixed-capacity storage, so the eigensolver does no heap work (#21).
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 3, 3>;
  Small P(d, d);
  for (Eigen::Index i = 0; i < d; ++i)
    for (Eigen::Index j = 0; j < d; ++j) P(i, j) = osm.Lambda_inv(e.rows[static_cast<size_t>(i)], e.rows[static_cast<size_t>(j)]);
  const Eigen::SelfAdjointEigenSolver<Small> eig(Small(0.5 * (P + P.transpose())));
  const double tol = 1e-12 * std::max(eig.eigenvalues().maxCoeff(), 0.0);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  e.mass.resize(d);
  e.directions = Eigen::MatrixXd::Zero(3, d);
  e.task_directions.resize(d, d);
  for (Eigen::Index k = 0; k < d; ++k) {  // ascending mu: the largest mass first
    const double mu = eig.eigenvalues()(k);
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    v.head(d) = eig.eigenvectors().col(k);
    Eigen::Index big = 0;
    v.cwiseAbs().maxCoeff(&big);
    if (v(big) < 0) v = -v;  // a deterministic sign
    e.task_directions.col(k) = v.head(d);
    for (Eigen::Index i = 0; i < d; ++i) e.directions(e.axes[static_cast<size_t>(i)], k) = v(i);
    e.mass(k) = mu > tol ? 1.0 / mu : kInf;
  }
  const double lo = eig.eigenvalues()(0), hi = eig.eigenvalues()(d - 1);
  e.anisotropy = lo > tol ? hi / lo : kInf;
  return e;
}

}  // namespace opspace
