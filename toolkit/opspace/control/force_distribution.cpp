#include <opspace/control/force_distribution.hpp>
#include <opspace/errors.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace opspace {

namespace {

// W_i^-1 = (J_i J_i^T)^-1 for every arm, after the size and finiteness checks.
std::vector<Eigen::MatrixXd> inverseWeights(const std::vector<Eigen::MatrixXd>& J, const Eigen::VectorXd& F) {
  if (J.size() < 2) throw BadInput("force distribution: needs at least two arms");
  const Eigen::Index m = F.size();
  if (!F.allFinite()) throw BadInput("force distribution: non-finite total force");
  std::vector<Eigen::MatrixXd> Winv;
  for (size_t i = 0; i < J.size(); ++i) {
    if (J[i].rows() != m) throw BadInput("force distribution: J_" + std::to_string(i + 1) + " has the wrong number of rows");
    const auto llt = (J[i] * J[i].transpose()).llt();
    if (llt.info() != Eigen::Success)
      throw BadInput("force distribution: arm " + std::to_string(i + 1) + " is singular at the grasp (J J^T not invertible)");
    Winv.push_back(llt.solve(Eigen::MatrixXd::Identity(m, m)));
  }
  return Winv;
}

void checkPair(const SqueezePair& pr, size_t n) {
  if (pr.i < 0 || pr.j < 0 || pr.i >= static_cast<int>(n) || pr.j >= static_cast<int>(n) || pr.i == pr.j)
    throw BadInput("internal forces: bad grasp pair (" + std::to_string(pr.i) + ", " + std::to_string(pr.j) + ") for " +
                                std::to_string(n) + " grasps");
}

}  // namespace

std::vector<Eigen::VectorXd> minimumEffortDistribution(const std::vector<Eigen::MatrixXd>& J, const Eigen::VectorXd& F) {
  const std::vector<Eigen::MatrixXd> Winv = inverseWeights(J, F);
  const Eigen::Index m = F.size();
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(m, m);
  for (const auto& W : Winv) sum += W;
  const Eigen::VectorXd lambda = sum.llt().solve(F);
  std::vector<Eigen::VectorXd> out;
  for (const auto& W : Winv) out.push_back(W * lambda);
  return out;
}

std::vector<Eigen::VectorXd> minimumEffortDistribution(const std::vector<Eigen::MatrixXd>& J, const Eigen::VectorXd& F,
                                                       const VirtualLinkage& linkage, const std::vector<SqueezePair>& commanded) {
  if (commanded.empty()) return minimumEffortDistribution(J, F);
  const std::vector<Eigen::MatrixXd> Winv = inverseWeights(J, F);
  if (linkage.grasps() != J.size()) throw BadInput("force distribution: the linkage has a different number of grasps");
  const Eigen::Index m = F.size(), N = static_cast<Eigen::Index>(J.size()), c = static_cast<Eigen::Index>(commanded.size());
  if (linkage.tensionReader({}).cols() != m * N)
    throw BadInput("force distribution: the linkage's task has " + std::to_string(linkage.tensionReader({}).cols() / N) +
                   " rows, the wrench " + std::to_string(m));
  std::vector<size_t> members;
  Eigen::VectorXd d(m + c);
  d.head(m) = F;
  for (Eigen::Index k = 0; k < c; ++k) {
    const SqueezePair& p = commanded[static_cast<size_t>(k)];
    members.push_back(linkage.member(p.i, p.j));
    if (!std::isfinite(p.tension)) throw BadInput("force distribution: non-finite commanded tension");
    d(m + k) = p.tension;
  }
  Eigen::MatrixXd C(m + c, N * m);
  for (Eigen::Index k = 0; k < N; ++k) C.block(0, k * m, m, m).setIdentity();
  C.bottomRows(c) = linkage.tensionReader(members);
  Eigen::MatrixXd WinvCt(N * m, m + c);  // blockdiag(W_i^-1) C^T
  for (Eigen::Index k = 0; k < N; ++k) WinvCt.middleRows(k * m, m) = Winv[static_cast<size_t>(k)] * C.middleCols(k * m, m).transpose();
  const auto llt = (C * WinvCt).llt();
  if (llt.info() != Eigen::Success) throw BadInput("force distribution: the commanded tension members are not independent");
  const Eigen::VectorXd x = WinvCt * llt.solve(d);
  std::vector<Eigen::VectorXd> out;
  for (Eigen::Index k = 0; k < N; ++k) out.push_back(x.segment(k * m, m));
  return out;
}

std::vector<Eigen::VectorXd> internalWrenches(const std::vector<Eigen::Vector3d>& g, const Eigen::Vector3d& P,
                                              const std::vector<SqueezePair>& pairs, const TaskSelection& task) {
  std::vector<Eigen::VectorXd> out(g.size(), Eigen::VectorXd::Zero(task.size()));
  for (const auto& pr : pairs) {
    checkPair(pr, g.size());
    const Eigen::Vector3d d = g[static_cast<size_t>(pr.j)] - g[static_cast<size_t>(pr.i)];
    if (d.norm() < 1e-9) throw BadInput("internal forces: grasps " + std::to_string(pr.i) + " and " + std::to_string(pr.j) + " coincide");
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

VirtualLinkage::VirtualLinkage(std::vector<Eigen::Vector3d> grasp_points, const Eigen::Vector3d& P, TaskSelection task)
    : grasps_(std::move(grasp_points)), P_(P), task_(std::move(task)) {
  const size_t n = grasps_.size();
  if (n < 2) throw BadInput("virtual linkage: needs at least two grasps");
  std::vector<int> force_rows;
  for (int r = 0; r < task_.size(); ++r)
    if (task_.rows[static_cast<size_t>(r)] < 3) force_rows.push_back(r);
  if (force_rows.empty()) throw BadInput("virtual linkage: the task " + task_.describe() + " has no force rows");
  for (int i = 0; i < static_cast<int>(n); ++i)
    for (int j = i + 1; j < static_cast<int>(n); ++j) members_.push_back(SqueezePair{i, j, 0.0});
  const Eigen::Index m = task_.size(), M = static_cast<Eigen::Index>(members_.size()), N = static_cast<Eigen::Index>(n);
  U_ = Eigen::MatrixXd::Zero(m * N, M);
  for (Eigen::Index k = 0; k < M; ++k) {
    SqueezePair unit = members_[static_cast<size_t>(k)];
    unit.tension = 1.0;
    const auto w = internalWrenches(grasps_, P_, {unit}, task_);
    for (Eigen::Index a = 0; a < N; ++a) U_.block(a * m, k, m, 1) = w[static_cast<size_t>(a)];
  }
  // U_f: the force rows of U; reader = U_f^+ scattered back onto the force rows.
  const Eigen::Index nf = static_cast<Eigen::Index>(force_rows.size());
  Eigen::MatrixXd Uf(nf * N, M);
  for (Eigen::Index a = 0; a < N; ++a)
    for (Eigen::Index r = 0; r < nf; ++r) Uf.row(a * nf + r) = U_.row(a * m + force_rows[static_cast<size_t>(r)]);
  const Eigen::MatrixXd pinv = Uf.completeOrthogonalDecomposition().pseudoInverse();
  reader_ = Eigen::MatrixXd::Zero(M, m * N);
  for (Eigen::Index a = 0; a < N; ++a)
    for (Eigen::Index r = 0; r < nf; ++r) reader_.col(a * m + force_rows[static_cast<size_t>(r)]) = pinv.col(a * nf + r);
}

size_t VirtualLinkage::member(int i, int j) const {
  checkPair(SqueezePair{i, j, 0.0}, grasps_.size());
  const int a = std::min(i, j), b = std::max(i, j);
  for (size_t k = 0; k < members_.size(); ++k)
    if (members_[k].i == a && members_[k].j == b) return k;
  throw std::logic_error("virtual linkage: member table");  // unreachable: every pair has a member
}

Eigen::VectorXd VirtualLinkage::tensions(const std::vector<Eigen::VectorXd>& F) const {
  const Eigen::Index m = task_.size();
  if (F.size() != grasps_.size()) throw BadInput("virtual linkage: " + std::to_string(F.size()) + " wrenches for " +
                                                              std::to_string(grasps_.size()) + " grasps");
  Eigen::VectorXd f(m * static_cast<Eigen::Index>(F.size()));
  for (size_t a = 0; a < F.size(); ++a) {
    if (F[a].size() != m) throw BadInput("virtual linkage: wrench " + std::to_string(a + 1) + " has the wrong size");
    f.segment(static_cast<Eigen::Index>(a) * m, m) = F[a];
  }
  return reader_ * f;
}

Eigen::MatrixXd VirtualLinkage::tensionReader(const std::vector<size_t>& members) const {
  Eigen::MatrixXd R(static_cast<Eigen::Index>(members.size()), reader_.cols());
  for (size_t k = 0; k < members.size(); ++k) R.row(static_cast<Eigen::Index>(k)) = reader_.row(static_cast<Eigen::Index>(members.at(k)));
  return R;
}

void VirtualLinkage::setTensions(std::vector<Eigen::VectorXd>& F, const std::vector<SqueezePair>& commanded) const {
  if (commanded.empty()) return;
  const Eigen::VectorXd t = tensions(F);
  const Eigen::Index c = static_cast<Eigen::Index>(commanded.size()), m = task_.size();
  std::vector<size_t> idx;
  Eigen::VectorXd dt(c);
  Eigen::MatrixXd Uc(U_.rows(), c);
  for (Eigen::Index k = 0; k < c; ++k) {
    const SqueezePair& p = commanded[static_cast<size_t>(k)];
    idx.push_back(member(p.i, p.j));
    dt(k) = p.tension - t(static_cast<Eigen::Index>(idx.back()));
    Uc.col(k) = U_.col(static_cast<Eigen::Index>(idx.back()));
  }
  const Eigen::MatrixXd RU = tensionReader(idx) * Uc;  // the identity when the members are independent
  const auto lu = RU.fullPivLu();
  if (lu.rank() < c) throw BadInput("virtual linkage: the commanded tension members are not independent");
  const Eigen::VectorXd add = Uc * lu.solve(dt);
  for (size_t a = 0; a < F.size(); ++a) F[a] += add.segment(static_cast<Eigen::Index>(a) * m, m);
}

}  // namespace opspace
