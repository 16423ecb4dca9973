#pragma once
// Kinematic singularity measures (paper section 5.3, eqs. 27-28); the control strategy that
// uses them is toolkit/control/singularity_control.
//   s(q) = det J (square J) or det(J J^T) (redundant), always from the model's J;
//   generic route, any URDF: the SVD of J, J = U S V^T: singular values (descending), task
//   directions U (the last columns are the directions the task cannot move along near a
//   singularity) and joint directions V;
//   analytic route, shipped robots with a closed-form det J: its factors s_i(q), e.g. for the
//   PUMA 560 det J = a2 (d4 c3 + a3 s3)(a2 c2 - a3 c23 + d4 s23) s5 (elbow, shoulder, wrist).
//   The analytic factors come with their names and meaning; the directions are numeric (SVD);
//   numeric route, any URDF (numeric_singularities.hpp): the factor sigma_min, the smallest
//   singular value of J with a sign that stays continuous along a path, and its analytic
//   gradient d sigma / dq_k = u^T (dJ/dq_k) v.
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
/// As analyzeJacobian, without U and V (left empty): sigma, measure, condition and rank. For
/// m <= 6 rows and n <= 64 columns it takes the fixed-size route of
/// detail/small_singular_values (no heap work, about a third of JacobiSVD's time with U); beyond
/// that, Eigen's JacobiSVD without vectors. The studies' sigma columns use it (#21).
JacobianSvd analyzeJacobianValues(const Eigen::MatrixXd& J, double relative_tolerance = 1e-8);

struct SingularityFactor {
  std::string name;      ///< "elbow", "shoulder", "wrist", "sigma_min", ...
  std::string meaning;   ///< what vanishes, in words
  double value = 0;      ///< s_i(q)
  double eta = 0;        ///< neighbourhood half-width (eq. 28)
  Eigen::VectorXd gradient;  ///< ds_i/dq, analytic (size nq)
  bool inside() const { return std::abs(value) <= eta; }
};

/// The factors of one robot's task at one q.
struct SingularityFactors {
  std::vector<SingularityFactor> factors;
  /// det J = constant * product of the closed-form factors' values (square J), or, for the
  /// numeric factor alone, det J = constant * sigma_min; 0 where no such product exists (a
  /// redundant J). With both kinds (CombinedSingularityModel) it is the closed forms'.
  double constant = 1.0;
  std::string task;       ///< the task whose Jacobian the factors belong to
  /// With the numeric factor sigma_min (empty otherwise): its singular pair, sigma_min = u^T J v,
  /// with the signs the path has followed (SingularityModel::follow).
  Eigen::VectorXd u, v;
};
using AnalyticSingularities = SingularityFactors;  ///< the name before numeric factors existed

/// Singularity factors s_i(q) of one robot's task: functions that vanish where J loses rank,
/// each with its analytic gradient, for the neighbourhoods D_i (eq. 28) and the section 5.3
/// controller. Two kinds:
///   closed forms of one particular robot (AnalyticSingularityModel, below);
///   the numeric factor of any robot (NumericSingularityModel,
///   toolkit/dynamics/numeric_singularities.hpp): the signed smallest singular value of J.
class SingularityModel {
 public:
  virtual ~SingularityModel() = default;
  /// The robot it describes, for messages ("PUMA 560").
  virtual std::string robot() const = 0;
  /// Whether the factors describe this operational point's task (the link, the rows, the point).
  virtual bool appliesTo(const OperationalPoint& point) const = 0;
  /// What task that is, in words.
  virtual std::string task() const = 0;
  /// The factor names, in evaluate() order.
  virtual std::vector<std::string> factorNames() const = 0;
  /// The factors at q, each with its analytic gradient and its neighbourhood half-width `eta`
  /// (eq. 28, in the factor's units). Throws BadInput for a q of the wrong size.
  virtual SingularityFactors evaluate(const Eigen::VectorXd& q, double eta = 0.05) const = 0;
  /// The factors at q continued from `previous`, the factors at an earlier point of the same
  /// path: a factor whose sign evaluate() cannot fix from q alone (the smallest singular value
  /// of a redundant J) keeps the sign the path gives it, so that it changes sign where the path
  /// crosses the singularity. Closed forms are functions of q: the default is evaluate(q, eta).
  virtual SingularityFactors follow(const Eigen::VectorXd& q, double eta, const SingularityFactors& previous) const {
    (void)previous;
    return evaluate(q, eta);
  }
  /// Whether the factors are closed forms (true) or computed from the SVD (false).
  virtual bool analytic() const { return true; }
  /// One named factor; throws BadInput naming the robot and the factors it has.
  SingularityFactor factor(const std::string& name, const Eigen::VectorXd& q, double eta = 0.05) const;
  /// factor() along a path (follow()).
  SingularityFactor followFactor(const std::string& name, const Eigen::VectorXd& q, double eta,
                                 const SingularityFactors& previous) const;
};

/// The closed-form factors of det J of one particular robot. Generic code never names a robot:
/// a model is registered by the system that knows it (systems/: findAnalyticSingularities
/// matches a robot model by its structure, joint names and geometry, never by a file name) or
/// written by a user for their own robot.
class AnalyticSingularityModel : public SingularityModel {};

}  // namespace opspace
