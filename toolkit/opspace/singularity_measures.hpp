#pragma once
// Kinematic singularity measures (paper section 5.3, eqs. 27-28). Work in progress for
// issue #6: the measures and the neighbourhoods; the control strategy follows.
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
  bool inside() const { return std::abs(value) <= eta; }
};

struct AnalyticSingularities {
  std::vector<SingularityFactor> factors;
  double constant = 1.0;  ///< det J = constant * product of the factor values
};

/// The analytic factors of det J for a shipped robot ("puma560", "stanford_arm", "planar_2r"),
/// with the full 6-D task at any point of the tip link (for the planar arm: (x, y) of the tip
/// point itself, since a 2-D det J depends on the point); empty
/// for robots without a closed form (use analyzeJacobian). `eta` gives each factor's
/// neighbourhood, in the factor's own units (default 0.05).
std::optional<AnalyticSingularities> analyticSingularities(const std::string& robot, const Eigen::VectorXd& q,
                                                           double eta = 0.05);

}  // namespace opspace
