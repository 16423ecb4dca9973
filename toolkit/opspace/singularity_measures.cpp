#include "opspace/singularity_measures.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace opspace {

JacobianSvd analyzeJacobian(const Eigen::MatrixXd& J, double tol) {
  if (J.rows() == 0 || J.rows() > J.cols()) throw std::invalid_argument("analyzeJacobian: need 0 < m <= n");
  if (!J.allFinite()) throw std::invalid_argument("analyzeJacobian: non-finite Jacobian");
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

std::optional<AnalyticSingularities> analyticSingularities(const std::string& robot, const Eigen::VectorXd& q, double eta) {
  AnalyticSingularities a;
  auto need = [&](int n) {
    if (q.size() != n) throw std::invalid_argument("analyticSingularities: " + robot + " has " + std::to_string(n) +
                                                   " coordinates, got " + std::to_string(q.size()));
  };
  if (robot == "puma560") {
    need(6);
    // Armstrong, Khatib & Burdick (1986) lengths, as in systems/models/puma560.urdf.
    const double a2 = 0.4318, a3 = 0.0203, d4 = 0.4331;
    const double c2 = std::cos(q(1)), s3 = std::sin(q(2)), c3 = std::cos(q(2));
    const double s23 = std::sin(q(1) + q(2)), c23 = std::cos(q(1) + q(2));
    a.constant = a2;
    a.factors = {{"elbow", "the forearm is stretched along the upper arm (d4 c3 + a3 s3 = 0)", d4 * c3 + a3 * s3, eta},
                 {"shoulder", "the wrist centre is on the axis of joint 1 (a2 c2 - a3 c23 + d4 s23 = 0)",
                  a2 * c2 - a3 * c23 + d4 * s23, eta},
                 {"wrist", "the axes of joints 4 and 6 are aligned (sin q5 = 0)", std::sin(q(4)), eta}};
    return a;
  }
  if (robot == "stanford_arm") {
    need(6);
    a.factors = {{"shoulder", "the arm is along the axis of joint 1 (sin q2 = 0)", std::sin(q(1)), eta},
                 {"extension", "the prismatic extension d3 is zero (d3^2 = 0)", q(2) * q(2), eta * eta},
                 {"wrist", "the axes of joints 4 and 6 are aligned (sin q5 = 0)", std::sin(q(4)), eta}};
    return a;
  }
  if (robot == "planar_2r") {
    need(2);
    a.constant = 1.0 * 0.8;  // l1 l2 (systems/models/planar_2r.urdf)
    a.factors = {{"elbow", "the arm is straight or folded (sin q2 = 0)", std::sin(q(1)), eta}};
    return a;
  }
  return std::nullopt;
}

}  // namespace opspace
