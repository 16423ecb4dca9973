#include <opspace/dynamics/singularity_measures.hpp>
#include <opspace/errors.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <utility>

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

namespace {
Eigen::VectorXd unit(Eigen::Index n, std::initializer_list<std::pair<Eigen::Index, double>> entries) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  for (const auto& [i, v] : entries) g(i) = v;
  return g;
}
}  // namespace

std::optional<AnalyticSingularities> analyticSingularities(const std::string& robot, const Eigen::VectorXd& q, double eta) {
  AnalyticSingularities a;
  auto need = [&](int n) {
    if (q.size() != n) throw BadInput("analyticSingularities: " + robot + " has " + std::to_string(n) +
                                                   " coordinates, got " + std::to_string(q.size()));
  };
  if (robot == "puma560") {
    need(6);
    // Armstrong, Khatib & Burdick (1986) lengths, as in systems/models/puma560.urdf.
    const double a2 = 0.4318, a3 = 0.0203, d4 = 0.4331;
    const double c2 = std::cos(q(1)), s2 = std::sin(q(1)), s3 = std::sin(q(2)), c3 = std::cos(q(2));
    const double s23 = std::sin(q(1) + q(2)), c23 = std::cos(q(1) + q(2));
    a.constant = a2;
    a.task = "full 6-D task at any point of link6";
    a.factors = {{"elbow", "the forearm is stretched along the upper arm (d4 c3 + a3 s3 = 0)", d4 * c3 + a3 * s3, eta,
                  unit(6, {{2, -d4 * s3 + a3 * c3}})},
                 {"shoulder", "the wrist centre is on the axis of joint 1 (a2 c2 - a3 c23 + d4 s23 = 0)",
                  a2 * c2 - a3 * c23 + d4 * s23, eta,
                  unit(6, {{1, -a2 * s2 + a3 * s23 + d4 * c23}, {2, a3 * s23 + d4 * c23}})},
                 {"wrist", "the axes of joints 4 and 6 are aligned (sin q5 = 0)", std::sin(q(4)), eta,
                  unit(6, {{4, std::cos(q(4))}})}};
    return a;
  }
  if (robot == "stanford_arm") {
    need(6);
    a.task = "full 6-D task at any point of the tool link";
    a.factors = {{"shoulder", "the arm is along the axis of joint 1 (sin q2 = 0)", std::sin(q(1)), eta,
                  unit(6, {{1, std::cos(q(1))}})},
                 {"extension", "the prismatic extension d3 is zero (d3^2 = 0)", q(2) * q(2), eta * eta,
                  unit(6, {{2, 2.0 * q(2)}})},
                 {"wrist", "the axes of joints 4 and 6 are aligned (sin q5 = 0)", std::sin(q(4)), eta,
                  unit(6, {{4, std::cos(q(4))}})}};
    return a;
  }
  if (robot == "planar_2r") {
    need(2);
    a.constant = 1.0 * 0.8;  // l1 l2 (systems/models/planar_2r.urdf)
    a.task = "(x, y) of the tip point";
    a.factors = {{"elbow", "the arm is straight or folded (sin q2 = 0)", std::sin(q(1)), eta, unit(2, {{1, std::cos(q(1))}})}};
    return a;
  }
  if (robot == "panda") {
    need(7);
    // systems/models/panda.urdf: S-to-elbow 0.316 along axis 3, elbow offsets +-0.0825,
    // elbow-to-W 0.384. In link 3's frame, SW = (a (1 - c4) - d5 s4, 0, d3 + d5 c4 - a s4), so
    // |SW|^2 = const + 2 (d3 d5 - a^2) c4 - 2 a (d3 + d5) s4.
    const double d3 = 0.316, d5 = 0.384, off = 0.0825;
    const double s4 = std::sin(q(3)), c4 = std::cos(q(3));
    a.constant = 0.0;
    a.task = "3-D position of the wrist point (origin of panda_link5)";
    a.factors = {{"elbow", "the shoulder-to-wrist distance is at its maximum (d|SW|/dq4 = 0)",
                  -(d3 * d5 - off * off) * s4 - off * (d3 + d5) * c4, eta,
                  unit(7, {{3, -(d3 * d5 - off * off) * c4 + off * (d3 + d5) * s4}})}};
    return a;
  }
  return std::nullopt;
}

bool analyticFactorsApply(const std::string& robot, const OperationalPoint& point) {
  const std::vector<int>& rows = point.task.rows;
  const bool full = point.task.size() == 6, at_origin = point.p_L.isZero(0.0);
  if (robot == "puma560") return full && point.link == "link6";
  if (robot == "stanford_arm") return full && point.link == "tool";
  if (robot == "planar_2r") return rows == std::vector<int>{0, 1} && point.link == "tip" && at_origin && point.R_BT.isIdentity(0.0);
  if (robot == "panda") return rows == std::vector<int>{0, 1, 2} && point.link == "panda_link5" && at_origin;
  return false;
}

std::vector<std::string> analyticFactorNames(const std::string& robot) {
  if (robot == "puma560") return {"elbow", "shoulder", "wrist"};
  if (robot == "stanford_arm") return {"shoulder", "extension", "wrist"};
  if (robot == "planar_2r" || robot == "panda") return {"elbow"};
  return {};
}

SingularityFactor analyticFactor(const std::string& robot, const std::string& factor, const Eigen::VectorXd& q,
                                 double eta) {
  const auto all = analyticSingularities(robot, q, eta);
  if (!all) throw BadInput("no analytic singularity factors for robot '" + robot + "'");
  std::string names;
  for (const auto& f : all->factors) {
    if (f.name == factor) return f;
    names += (names.empty() ? "" : ", ") + f.name;
  }
  throw BadInput("robot '" + robot + "' has no singularity factor '" + factor + "' (it has " + names + ")");
}

}  // namespace opspace
