#include <opspace/dynamics/numeric_singularities.hpp>
#include <opspace/errors.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

namespace opspace {

namespace {

std::string describePoint(const OperationalPoint& p) {
  std::ostringstream s;
  s << p.task.describe() << " of the point (" << p.p_L.x() << ", " << p.p_L.y() << ", " << p.p_L.z() << ") of '" << p.link
    << "'";
  if (!p.R_BT.isIdentity(1e-12)) s << " in a rotated task frame";
  return s.str();
}

// The sign convention of a fresh singular pair: u's largest component positive, v with J v = sigma u.
void normalizePair(Eigen::VectorXd& u, Eigen::VectorXd& v) {
  Eigen::Index k = 0;
  u.cwiseAbs().maxCoeff(&k);
  if (u(k) < 0) u = -u, v = -v;
}

}  // namespace

NumericSingularityModel::NumericSingularityModel(const RobotModel& robot, OperationalPoint point)
    : robot_(robot.name()), point_(std::move(point)) {
  if (robot.loopWeldCount() > 0)
    throw Unsupported("numeric singularity factor: " + robot.name() +
                      " has kinematic loops (its task Jacobian is not the tree's)");
  if (robot.nq() != robot.nv())
    throw Unsupported("numeric singularity factor: " + robot.name() + " has a floating or ball joint (nq != nv)");
  tree_ = KinematicTree::compile(robot);
  const int m = point_.task.size();
  if (m == 0 || m > tree_.nq())
    throw BadInput("numeric singularity factor: the task " + point_.task.describe() + " has " + std::to_string(m) +
                   " rows; " + robot.name() + " has " + std::to_string(tree_.nq()) +
                   " coordinates (sigma_min needs 0 < rows <= coordinates)");
  Eigen::Matrix3d R_BL;
  Eigen::Vector3d p_BL;
  body_ = tree_.body(point_.link, &R_BL, &p_BL);
  p_B_ = p_BL + R_BL * point_.p_L;
  task_ = describePoint(point_);
}

bool NumericSingularityModel::appliesTo(const OperationalPoint& p) const {
  return p.link == point_.link && p.task.rows == point_.task.rows && (p.p_L - point_.p_L).isZero(1e-12) &&
         (p.R_BT - point_.R_BT).isZero(1e-12);
}

void NumericSingularityModel::check(const Eigen::VectorXd& q) const {
  if (q.size() != tree_.nq())
    throw BadInput("numeric singularity factor: " + robot_ + " has " + std::to_string(tree_.nq()) +
                   " coordinates, got " + std::to_string(q.size()));
  if (!q.allFinite()) throw BadInput("numeric singularity factor: q has a non-finite value");
}

namespace {
// Rows of blockdiag(R_TB, R_TB) X: the task frame's components of a basic [v; w] matrix.
Eigen::MatrixXd taskRows(const OperationalPoint& p, const Eigen::MatrixXd& X) {
  Eigen::MatrixXd T(6, X.cols());
  T.topRows<3>() = p.R_BT.transpose() * X.topRows<3>();
  T.bottomRows<3>() = p.R_BT.transpose() * X.bottomRows<3>();
  Eigen::MatrixXd out(p.task.size(), X.cols());
  for (int i = 0; i < p.task.size(); ++i) out.row(i) = T.row(p.task.rows[static_cast<size_t>(i)]);
  return out;
}
}  // namespace

namespace {
// The task Jacobian at q (with the pose it came from), and the gradient u^T (dJ/dq_k) v of u^T J v.
struct TaskJacobian {
  Eigen::MatrixXd J;
  KinematicTree::Pose pose;
};
TaskJacobian taskJacobian(const KinematicTree& tree, int body, const Eigen::Vector3d& p_B, const OperationalPoint& point,
                          const Eigen::VectorXd& q) {
  TaskJacobian t;
  tree.forwardKinematics(q, t.pose);
  Eigen::MatrixXd J0;
  tree.jacobian(t.pose, body, p_B, J0);
  t.J = taskRows(point, J0);
  return t;
}
Eigen::VectorXd pairGradient(const KinematicTree& tree, int body, const Eigen::Vector3d& p_B, const OperationalPoint& point,
                             const KinematicTree::Pose& pose, const Eigen::VectorXd& u, const Eigen::VectorXd& v) {
  std::vector<Eigen::MatrixXd> dJ;
  tree.jacobianDerivatives(pose, body, p_B, dJ);
  Eigen::VectorXd g(tree.nq());
  for (int k = 0; k < tree.nq(); ++k) g(k) = u.dot(taskRows(point, dJ[static_cast<size_t>(k)]) * v);
  return g;
}
}  // namespace

Eigen::MatrixXd NumericSingularityModel::jacobian(const Eigen::VectorXd& q) const {
  check(q);
  return taskJacobian(tree_, body_, p_B_, point_, q).J;
}

double NumericSingularityModel::gap(const Eigen::VectorXd& q) const {
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(jacobian(q)).singularValues();
  return s.size() < 2 ? std::numeric_limits<double>::infinity() : s(s.size() - 2) - s(s.size() - 1);
}

SingularityFactors NumericSingularityModel::at(const Eigen::VectorXd& q, double eta, const SingularityFactors* previous) const {
  check(q);
  const TaskJacobian tj = taskJacobian(tree_, body_, p_B_, point_, q);
  const Eigen::MatrixXd& J = tj.J;
  const Eigen::Index m = J.rows(), n = J.cols();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  Eigen::VectorXd u = svd.matrixU().col(m - 1), v = svd.matrixV().col(m - 1);
  const bool square = m == n;
  const bool follows = previous && previous->u.size() == m && previous->v.size() == n;
  if (follows) {
    if (u.dot(previous->u) < 0) u = -u, v = -v;
  } else {
    normalizePair(u, v);
  }
  double sign = 1.0;
  if (square) {
    sign = J.partialPivLu().determinant() < 0 ? -1.0 : 1.0;
  } else if (follows && v.dot(previous->v) < 0) {
    sign = -1.0;
  }
  v *= sign;  // u^T J v = sign * sigma_min

  SingularityFactor f;
  f.name = kFactor;
  f.meaning = std::string("the smallest singular value of J (") + (square ? "signed by det J" : "sign followed along the path") +
              ") vanishes";
  f.value = sign * sigma(m - 1);
  f.eta = eta;
  f.gradient = pairGradient(tree_, body_, p_B_, point_, tj.pose, u, v);
  SingularityFactors out;
  out.u = u;
  out.v = v;
  out.task = task_;
  out.constant = square ? sigma.head(m - 1).prod() : 0.0;
  out.factors.push_back(std::move(f));
  return out;
}

SingularityFactor NumericSingularityModel::latched(const Eigen::VectorXd& q, const Eigen::VectorXd& u,
                                                   const Eigen::VectorXd& v, double eta) const {
  check(q);
  if (u.size() != point_.task.size() || v.size() != tree_.nq())
    throw BadInput("numeric singularity factor: a latched pair needs u of size " + std::to_string(point_.task.size()) +
                   " and v of size " + std::to_string(tree_.nq()));
  const TaskJacobian tj = taskJacobian(tree_, body_, p_B_, point_, q);
  SingularityFactor f;
  f.name = kFactor;
  f.meaning = "u^T J v on the singular pair latched at the entry into the blended region";
  f.value = u.dot(tj.J * v);
  f.eta = eta;
  f.gradient = pairGradient(tree_, body_, p_B_, point_, tj.pose, u, v);
  return f;
}

SingularityFactors NumericSingularityModel::evaluate(const Eigen::VectorXd& q, double eta) const { return at(q, eta, nullptr); }

SingularityFactors NumericSingularityModel::follow(const Eigen::VectorXd& q, double eta, const SingularityFactors& previous) const {
  if (previous.u.size() != point_.task.size() || previous.v.size() != tree_.nq())
    throw BadInput("numeric singularity factor: `previous` is not the factors of this task (it carries no singular pair "
                   "of size " + std::to_string(point_.task.size()) + " x " + std::to_string(tree_.nq()) + ")");
  return at(q, eta, &previous);
}

CombinedSingularityModel::CombinedSingularityModel(std::vector<std::shared_ptr<const SingularityModel>> parts)
    : parts_(std::move(parts)) {
  if (parts_.empty()) throw BadInput("combined singularity model: no parts");
  std::set<std::string> seen;
  for (const auto& p : parts_) {
    if (!p) throw BadInput("combined singularity model: a null part");
    for (const std::string& n : p->factorNames())
      if (!seen.insert(n).second) throw BadInput("combined singularity model: two parts have a factor '" + n + "'");
  }
}

bool CombinedSingularityModel::appliesTo(const OperationalPoint& point) const {
  for (const auto& p : parts_)
    if (!p->appliesTo(point)) return false;
  return true;
}

std::vector<std::string> CombinedSingularityModel::factorNames() const {
  std::vector<std::string> out;
  for (const auto& p : parts_)
    for (std::string& n : p->factorNames()) out.push_back(std::move(n));
  return out;
}

bool CombinedSingularityModel::analytic() const {
  for (const auto& p : parts_)
    if (!p->analytic()) return false;
  return true;
}

SingularityFactors CombinedSingularityModel::merge(std::vector<SingularityFactors> each) const {
  SingularityFactors out;
  out.task = each.front().task;
  out.constant = each.front().constant;  // the first part's product formula (the closed forms')
  for (SingularityFactors& e : each) {
    for (SingularityFactor& f : e.factors) out.factors.push_back(std::move(f));
    if (e.u.size() > 0) out.u = std::move(e.u), out.v = std::move(e.v);
  }
  return out;
}

SingularityFactors CombinedSingularityModel::evaluate(const Eigen::VectorXd& q, double eta) const {
  std::vector<SingularityFactors> each;
  for (const auto& p : parts_) each.push_back(p->evaluate(q, eta));
  return merge(std::move(each));
}

SingularityFactors CombinedSingularityModel::follow(const Eigen::VectorXd& q, double eta, const SingularityFactors& previous) const {
  std::vector<SingularityFactors> each;
  for (const auto& p : parts_) each.push_back(p->follow(q, eta, previous));
  return merge(std::move(each));
}

const NumericSingularityModel* numericPart(const SingularityModel& model) {
  if (const auto* n = dynamic_cast<const NumericSingularityModel*>(&model)) return n;
  if (const auto* c = dynamic_cast<const CombinedSingularityModel*>(&model))
    for (const auto& p : c->parts())
      if (const NumericSingularityModel* n = numericPart(*p)) return n;
  return nullptr;
}

std::shared_ptr<const SingularityModel> singularityModelFor(const RobotModel& robot, const OperationalPoint& point,
                                                            std::shared_ptr<const SingularityModel> closed_forms) {
  if (closed_forms && !closed_forms->appliesTo(point)) closed_forms.reset();
  if (point.task.size() > robot.nv()) return closed_forms;  // J never has full row rank: no sigma_min
  std::shared_ptr<const SingularityModel> numeric;
  try {
    numeric = std::make_shared<NumericSingularityModel>(robot, point);
  } catch (const Unsupported&) {
    if (!closed_forms) throw;
    return closed_forms;
  }
  if (!closed_forms) return numeric;
  return std::make_shared<CombinedSingularityModel>(
      std::vector<std::shared_ptr<const SingularityModel>>{closed_forms, numeric});
}

}  // namespace opspace
