// Claim "panda_lambda" (§3, §5.1): see claims.hpp.

#include <Eigen/Eigenvalues>
#include <Simbody.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>

#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/studies/paper/claims.hpp>
#include <opspace/studies/paper/detail/claim_format.hpp>
#include <opspace/studies/paper/detail/claim_tolerance.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::studies::paper {

ClaimResult pandaLambdaClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("panda_lambda");
  c.command = "opspace paper (claim panda_lambda); opspace study run panda_lambda_eigenvalues";
  c.checks = {
      {"energy_metric", "|T(Jbar xdot) - 1/2 xdot^T Lambda xdot| / (1/2 xdot^T Lambda xdot), T Simbody's kinetic energy, against "
                        "64 n eps cond(A) cond(Lambda^-1)"},
      {"task_velocity", "max |J_simbody Jbar xdot - xdot| / max |xdot| against the same"},
      {"minimum_energy",
       "max(0, T(Jbar xdot) - T(Jbar xdot + (I - Jbar J) z)) / T(Jbar xdot) over 8 random z of relative size 1e-4 .. 1, "
       "against the same"},
  };
  const ShippedRobot shipped = findShippedRobot("panda");
  const RobotModel model = RobotModel::fromUrdfFile(shipped.urdf_path);
  OperationalPoint point;
  point.link = shipped.tip;
  point.p_L = shipped.point;
  point.task = TaskSelection::full();
  const Model api = Model::referencing(model, {point});
  const int n = model.nv();
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  SimTK::State state = model.defaultState();
  auto energy = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
    model.setState(state, q, qdot);
    return model.system().calcKineticEnergy(state);
  };
  long singular = 0;
  double lam_lo = std::numeric_limits<double>::infinity(), lam_hi = 0;
  const auto samples = claimSamples(model, &shipped.nominal_q, options.samples, options.seed);
  for (const auto& s : samples) {
    const std::string at = "panda, " + s.label;
    const OperationalSpaceModel osm = impl.operational_space(api, s.q, Eigen::VectorXd::Zero(n));
    if (osm.singular || !osm.Lambda || !osm.Jbar) {
      ++singular;
      for (auto& k : c.checks) ++k.skipped;
      continue;
    }
    const Eigen::MatrixXd& L = *osm.Lambda;
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(L, Eigen::EigenvaluesOnly).eigenvalues();
    lam_lo = std::min(lam_lo, ev(0));
    lam_hi = std::max(lam_hi, ev(ev.size() - 1));
    const double tol = detail::dynamicsTolerance(osm);
    Eigen::VectorXd xdot(point.task.size());
    for (Eigen::Index i = 0; i < xdot.size(); ++i) xdot(i) = normal(rng);
    const Eigen::VectorXd qdot = *osm.Jbar * xdot;
    const double metric = 0.5 * xdot.dot(L * xdot);
    const double T = energy(s.q, qdot);
    c.checks[0].record(std::abs(T - metric) / metric, tol, at);
    TaskKinematics tk;
    computeTaskKinematics(model, state, point, tk);  // the state holds (q, qdot) from energy()
    c.checks[1].record((tk.J * qdot - xdot).cwiseAbs().maxCoeff() / xdot.cwiseAbs().maxCoeff(), tol, at);
    const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(n, n) - *osm.Jbar * osm.task.J;
    double worst = 0;
    for (int k = 0; k < 8; ++k) {
      Eigen::VectorXd z(n);
      for (int i = 0; i < n; ++i) z(i) = normal(rng);
      const Eigen::VectorXd dq = N * z;
      const double size = std::pow(10.0, -4.0 + 4.0 * k / 7.0) * qdot.norm() / std::max(dq.norm(), 1e-300);
      worst = std::max({worst, T - energy(s.q, qdot + size * dq), T - energy(s.q, qdot - size * dq)});
    }
    c.checks[2].record(worst / T, tol, at);
  }
  std::ostringstream table;
  table << std::setw(8) << "samples" << std::setw(10) << "singular" << std::setw(26) << "eig(Lambda) range";
  for (const auto& k : c.checks) table << std::setw(18) << k.name;
  char range[64];
  std::snprintf(range, sizeof range, "%.3g .. %.3g", lam_lo, lam_hi);
  table << "\n" << std::setw(8) << samples.size() << std::setw(10) << singular << std::setw(26) << range;
  for (const auto& k : c.checks) table << std::setw(18) << detail::ratioText(k);
  table << "\n(worst residual / tolerance)\n";
  c.pass = c.allChecksPass();
  c.details = table.str();
  c.evidence = std::to_string(samples.size()) + " configurations, eigenvalues of Lambda " + range + "; " + detail::worstSummary(c);
  return c;
}

}  // namespace opspace::studies::paper
