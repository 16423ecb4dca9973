#include "control/force_distribution.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

namespace opspace {

std::vector<Eigen::VectorXd> minimumEffortDistribution(const std::vector<Eigen::MatrixXd>& J, const Eigen::VectorXd& F) {
  if (J.size() < 2) throw std::invalid_argument("force distribution: needs at least two arms");
  const Eigen::Index m = F.size();
  if (!F.allFinite()) throw std::invalid_argument("force distribution: non-finite total force");
  std::vector<Eigen::MatrixXd> Winv;
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(m, m);
  for (size_t i = 0; i < J.size(); ++i) {
    if (J[i].rows() != m) throw std::invalid_argument("force distribution: J_" + std::to_string(i + 1) + " has the wrong number of rows");
    const auto llt = (J[i] * J[i].transpose()).llt();
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument("force distribution: arm " + std::to_string(i + 1) + " is singular at the grasp (J J^T not invertible)");
    Winv.push_back(llt.solve(Eigen::MatrixXd::Identity(m, m)));
    sum += Winv.back();
  }
  const Eigen::VectorXd lambda = sum.llt().solve(F);
  std::vector<Eigen::VectorXd> out;
  for (const auto& W : Winv) out.push_back(W * lambda);
  return out;
}

std::vector<Eigen::VectorXd> internalWrenches(const std::vector<Eigen::Vector3d>& g, const Eigen::Vector3d& P,
                                              const std::vector<SqueezePair>& pairs, const TaskSelection& task) {
  std::vector<Eigen::VectorXd> out(g.size(), Eigen::VectorXd::Zero(task.size()));
  for (const auto& pr : pairs) {
    if (pr.i < 0 || pr.j < 0 || pr.i >= static_cast<int>(g.size()) || pr.j >= static_cast<int>(g.size()) || pr.i == pr.j)
      throw std::invalid_argument("internal forces: bad grasp pair (" + std::to_string(pr.i) + ", " + std::to_string(pr.j) + ")");
    const Eigen::Vector3d d = g[static_cast<size_t>(pr.j)] - g[static_cast<size_t>(pr.i)];
    if (d.norm() < 1e-9) throw std::invalid_argument("internal forces: grasps " + std::to_string(pr.i) + " and " + std::to_string(pr.j) + " coincide");
    const Eigen::Vector3d e = d.normalized();
    for (const auto& [k, sign] : {std::pair{pr.i, 1.0}, std::pair{pr.j, -1.0}}) {
      const Eigen::Vector3d f = sign * pr.tension * e;
      Eigen::Matrix<double, 6, 1> w;
      w << f, (g[static_cast<size_t>(k)] - P).cross(f);
      for (int r = 0; r < task.size(); ++r) out[static_cast<size_t>(k)](r) += w(task.rows[static_cast<size_t>(r)]);
    }
  }
  return out;
}

double measuredTension(const std::vector<Eigen::MatrixXd>& J, const std::vector<Eigen::VectorXd>& F,
                       const std::vector<Eigen::Vector3d>& g, const Eigen::Vector3d& P, const SqueezePair& pair,
                       const TaskSelection& task) {
  if (F.size() != J.size() || g.size() != J.size()) throw std::invalid_argument("measured tension: sizes");
  Eigen::VectorXd total = Eigen::VectorXd::Zero(task.size());
  for (const auto& f : F) total += f;
  const auto base = minimumEffortDistribution(J, total);
  const auto unit = internalWrenches(g, P, {SqueezePair{pair.i, pair.j, 1.0}}, task);
  double num = 0, den = 0;
  for (size_t k = 0; k < F.size(); ++k) {
    num += unit[k].dot(F[k] - base[k]);
    den += unit[k].squaredNorm();
  }
  return num / den;
}

}  // namespace opspace
