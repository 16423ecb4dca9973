#pragma once
// Kinematic singularity measures (paper section 5.3, eqs. 27-28); the control strategy that
// uses them is toolkit/control/singularity_control.
//   s(q) = det J (square J) or det(J J^T) (redundant), always from the model's J;
//   generic route, any URDF: the SVD of J, J = U S V^T: singular values (descending), task
//   directions U (the last columns are the directions the task cannot move along near a
//   singularity) and joint directions V;
//   analytic route, shipped robots with a closed-form det J: its factors s_i(q), e.g. for the
//   PUMA 560 det J = a2 (d4 c3 + a3 s3)(a2 c2 - a3 c23 + d4 s23) s5 (elbow, shoulder, wrist).
//   The analytic factors come with their names and meaning; the directions are numeric (SVD).
// Neighbourhoods D_i = { q : |s_i(q)| <= eta_i } (eq. 28).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include <opspace/dynamics/operational_point.hpp>

namespace opspace {

struct JacobianSvd {
  Eigen::VectorXd sigma;  ///< singular values, descending
  Eigen::MatrixXd U;      ///< m x m task directions
  Eigen::MatrixXd V;      ///< n x min(m, n) joint directions
  double measure = 0;     ///< det J (m = n) or det(J J^T) (m < n)
  double condition = 0;   ///< sigma_max / sigma_min (+inf at a singularity)
  int rank = 0;           ///< singular values above relative_tolerance * sigma_max
};
JacobianSvd analyzeJacobian(const Eigen::MatrixXd& J, double relative_tolerance = 1e-8);

struct SingularityFactor {
  std::string name;      ///< "elbow", "shoulder", "wrist", ...
  std::string meaning;   ///< what vanishes, in words
  double value = 0;      ///< s_i(q)
  double eta = 0;        ///< neighbourhood half-width (eq. 28)
  Eigen::VectorXd gradient;  ///< ds_i/dq, analytic (size nq)
  bool inside() const { return std::abs(value) <= eta; }
};

struct AnalyticSingularities {
  std::vector<SingularityFactor> factors;
  double constant = 1.0;  ///< det J = constant * product of the factor values
  std::string task;       ///< the task whose Jacobian the factors belong to
};

/// The analytic factors of det J for a shipped robot, each with its analytic gradient:
///   "puma560", "stanford_arm": the full 6-D task at any point of the tip link;
///   "planar_2r": (x, y) of the tip point itself (a 2-D det J depends on the point);
///   "panda": the 3-D position of the wrist point W, the origin of panda_link5 where the axes
///     of joints 5 and 6 meet. Joints 1-3 form a spherical shoulder S, so |SW| depends on q4
///     alone and the only factor is the elbow one, s = 1/2 d|SW|^2/dq4; det(J J^T) vanishes
///     with it (a product formula does not hold for a redundant J, so `constant` is 0).
/// Empty for robots without a closed form (use analyzeJacobian). `eta` gives each factor's
/// neighbourhood, in the factor's own units (default 0.05).
std::optional<AnalyticSingularities> analyticSingularities(const std::string& robot, const Eigen::VectorXd& q,
                                                           double eta = 0.05);

/// Whether analyticSingularities(robot, .) describes this operational point's task: the link
/// and the task rows listed above (and, for planar_2r and panda, the point itself).
bool analyticFactorsApply(const std::string& robot, const OperationalPoint& point);

/// The names of the robot's analytic factors, in analyticSingularities order (empty: none).
std::vector<std::string> analyticFactorNames(const std::string& robot);

/// One named factor of analyticSingularities (throws std::invalid_argument naming the robot
/// and the factors it has when there is no such factor).
SingularityFactor analyticFactor(const std::string& robot, const std::string& factor, const Eigen::VectorXd& q,
                                 double eta = 0.05);

}  // namespace opspace
