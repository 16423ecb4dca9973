// Claim "identities" (§3-5, eqs. 17-26): see claims.hpp.

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <Simbody.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>

#include <opspace/studies/paper/claims.hpp>
#include <opspace/studies/paper/detail/claim_format.hpp>
#include <opspace/studies/paper/detail/claim_tolerance.hpp>
#include <opspace/studies/paper/detail/point_acceleration.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::studies::paper {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

using detail::maxAbs;
double sigmaMax(const Eigen::MatrixXd& m) { return Eigen::JacobiSVD<Eigen::MatrixXd>(m).singularValues()(0); }

}  // namespace

ClaimResult identitiesClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("identities");
  c.command = "opspace paper (claim identities); opspace summary";
  c.checks = {
      {"J_Jbar_is_I", "max |J Jbar - I| against 64 n eps cond(Lambda^-1)"},
      {"NT_idempotent", "max |N^T N^T - N^T| / max(1, max |N^T|^2) against 64 n eps cond(Lambda^-1)"},
      {"J_Ainv_NT_zero", "||J A^-1 N^T||_2 / ||J A^-1||_2 (A^-1 by LU) against 64 n eps cond(Lambda^-1)"},
      {"Lambda_inverts_JAinvJT", "max |Lambda (J A^-1 J^T) - I|, A^-1 by LU, against 64 n eps cond(A) cond(Lambda^-1)"},
      {"eq22_forward_dynamics",
       "max |Lambda xddot + mu + p - F| / max(|F|, |Lambda xddot|, |mu|, |p|), xddot the point's acceleration as "
       "Simbody computes it (station and angular accelerations of its body) under Gamma = J^T F, against "
       "64 n eps cond(A) cond(Lambda^-1)"},
  };
  ClaimCheck &jjbar = c.checks[0], &idem = c.checks[1], &eq20 = c.checks[2], &sym = c.checks[3], &eq22 = c.checks[4];
  std::ostringstream table;
  table << std::left << std::setw(14) << "robot" << std::right << std::setw(8) << "samples" << std::setw(9) << "singular";
  for (const auto& k : c.checks) table << std::setw(22) << k.name;
  table << "\n" << std::setw(31) << "" << "(worst residual / tolerance)\n";
  long total = 0;
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const SystemRegistry registry = claimRegistry(options);
  for (const auto& robot : registry.robots()) {
    const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
    const OperationalPoint point = shippedPoint(robot);
    const Model api = Model::referencing(model, {point});
    std::vector<ClaimCheck> mine = c.checks;  // this robot's worst, for the table
    for (auto& k : mine) k = ClaimCheck{k.name, k.what};
    long singular = 0;
    const auto samples = claimSamples(model, &robot.nominal_q, options.samples, options.seed);
    SimTK::State state = model.defaultState();
    for (const auto& s : samples) {
      ++total;
      const std::string at = robot.name + ", " + s.label;
      const OperationalSpaceModel osm = impl.operational_space(api, s.q, s.qdot);
      if (osm.singular || !osm.Lambda || !osm.Jbar || !osm.N_T || !osm.mu || !osm.p) {
        ++singular;
        for (auto* k : {&jjbar, &idem, &eq20, &sym, &eq22}) ++k->skipped;
        continue;
      }
      const Eigen::MatrixXd& A = osm.joint.A;
      const Eigen::MatrixXd& J = osm.task.J;
      const Eigen::MatrixXd& L = *osm.Lambda;
      const Eigen::MatrixXd& NT = *osm.N_T;
      const int n = static_cast<int>(A.rows()), m = static_cast<int>(J.rows());
      const double tol = 64.0 * n * kEps * osm.cond_Lambda_inv;
      auto both = [&](int index, double residual, double tolerance) {
        c.checks[index].record(residual, tolerance, at);
        mine[index].record(residual, tolerance, at);
      };
      both(0, maxAbs(J * *osm.Jbar - Eigen::MatrixXd::Identity(m, m)), tol);
      both(1, maxAbs(NT * NT - NT) / std::max(1.0, maxAbs(NT) * maxAbs(NT)), tol);
      const Eigen::MatrixXd JAinv = A.partialPivLu().solve(J.transpose()).transpose();
      both(2, sigmaMax(JAinv * NT) / sigmaMax(JAinv), tol);
      const double tol22 = detail::dynamicsTolerance(osm);
      both(3, maxAbs(L * (JAinv * J.transpose()) - Eigen::MatrixXd::Identity(m, m)), tol22);
      // eq. 22 against Simbody's own forward dynamics (its O(n) articulated-body route).
      Eigen::VectorXd F(m);
      for (int i = 0; i < m; ++i) F(i) = normal(rng) * std::max(1.0, osm.p->cwiseAbs().maxCoeff());
      model.setState(state, s.q, s.qdot);
      model.setJointForces(state, J.transpose() * F);
      model.system().realize(state, SimTK::Stage::Acceleration);
      // The point's acceleration from Simbody's own kinematics (not J qddot + Jdot qdot, which
      // would take J and Jdot qdot from the route under test): rows [a; alpha] in the task frame.
      const Eigen::VectorXd xddot = detail::pointAcceleration(model, state, point);
      const Eigen::VectorXd Lx = L * xddot;
      const double scale = std::max({F.cwiseAbs().maxCoeff(), Lx.cwiseAbs().maxCoeff(), osm.mu->cwiseAbs().maxCoeff(),
                                     osm.p->cwiseAbs().maxCoeff()});
      both(4, (Lx + *osm.mu + *osm.p - F).cwiseAbs().maxCoeff() / scale, tol22);
    }
    table << std::left << std::setw(14) << robot.name << std::right << std::setw(8) << samples.size() << std::setw(9) << singular;
    for (const auto& k : mine) table << std::setw(22) << detail::ratioText(k);
    table << "\n";
  }
  c.pass = c.allChecksPass();
  c.details = table.str();
  c.evidence = std::to_string(total) + " configurations of " + std::to_string(registry.robots().size()) +
               " robots (nominal, " + std::to_string(options.samples) + " random, both limits, near zero each); " +
               detail::worstSummary(c);
  return c;
}

}  // namespace opspace::studies::paper
