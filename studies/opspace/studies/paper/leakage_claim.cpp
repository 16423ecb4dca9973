// Claim "leakage" (§5.1, eqs. 24-26): see claims.hpp.

#include <Eigen/LU>
#include <Eigen/SVD>
#include <Simbody.h>

#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

#include <opspace/studies/paper/claims.hpp>
#include <opspace/studies/paper/detail/claim_format.hpp>
#include <opspace/studies/paper/detail/claim_tolerance.hpp>
#include <opspace/studies/paper/detail/point_acceleration.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::studies::paper {
ClaimResult leakageClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("leakage");
  c.command = "opspace paper (claim leakage)";
  c.checks = {
      {"jbar_no_leak",
       "|dxddot| / |J A^-1 Gamma_0| under Gamma = g + N^T Gamma_0 at rest, dxddot Simbody's acceleration of the point, against "
       "64 n eps cond(A) cond(Lambda^-1)"},
      {"pseudo_inverse_leaks",
       "1e-3 / (the median over a system's configurations of the same leak fraction with N_+^T = I - J^T (J J^T)^-1 J) against "
       "1: the kinematic projector must leak at least 0.1 % at the typical configuration, or the measurement could not see a "
       "leak (one sample per system; a random Gamma_0 can fall where one configuration leaks less)"},
      {"dls_leaks", "1e-3 / (the median leak fraction with N_dls^T = I - J^T (J J^T + rho^2 I)^-1 J, rho = 0.01 sigma_max(J)) "
                    "against 1, one sample per system"},
  };
  std::mt19937 rng(options.seed + 5u);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::ostringstream table;
  table << std::left << std::setw(18) << "system" << std::right << std::setw(8) << "samples" << std::setw(20) << "median leak J+"
        << std::setw(20) << "median leak DLS";
  for (const auto& k : c.checks) table << std::setw(22) << k.name;
  table << "\n";
  struct System {
    std::string name;
    std::shared_ptr<const RobotModel> model;
    OperationalPoint point;
    Eigen::VectorXd nominal;
  };
  std::vector<System> systems;
  {
    const ShippedRobot panda = findShippedRobot("panda");
    systems.push_back({"panda", std::make_shared<const RobotModel>(RobotModel::fromUrdfFile(panda.urdf_path)), shippedPoint(panda),
                       panda.nominal_q});
    const MacroMiniModel mm = loadMacroMini(findShippedMacroMini("planar_3r_on_3r"));
    systems.push_back({"planar_3r_on_3r", mm.model, mm.shipped.operationalPoint(), mm.shipped.nominal_q});
  }
  long total = 0;
  for (const auto& sys : systems) {
    const RobotModel& model = *sys.model;
    const Model api = Model::referencing(model, {sys.point});
    std::vector<ClaimCheck> mine = c.checks;
    for (auto& k : mine) k = ClaimCheck{k.name, k.what};
    std::vector<double> leak_plus, leak_dls;
    const auto samples = claimSamples(model, &sys.nominal, options.samples, options.seed);
    SimTK::State state = model.defaultState();
    const Eigen::VectorXd rest = Eigen::VectorXd::Zero(model.nv());
    for (const auto& s : samples) {
      ++total;
      const std::string at = sys.name + ", " + s.label;
      const OperationalSpaceModel osm = impl.operational_space(api, s.q, rest);
      if (osm.singular || !osm.N_T) {
        for (auto& k : c.checks) ++k.skipped;
        continue;
      }
      const Eigen::MatrixXd& J = osm.task.J;
      const Eigen::Index n = J.cols(), m = J.rows();
      const Eigen::VectorXd& g = osm.joint.g;
      const double scale = std::max(1.0, g.cwiseAbs().maxCoeff());
      Eigen::VectorXd gamma0(n);
      for (Eigen::Index i = 0; i < n; ++i) gamma0(i) = normal(rng) * scale;
      // What the same torque would do to the task unprojected: the leak's unit.
      const Eigen::VectorXd unprojected = J * osm.joint.A.partialPivLu().solve(gamma0);
      auto leak = [&](const Eigen::MatrixXd& NT) {
        model.setState(state, s.q, rest);
        model.setJointForces(state, g + NT * gamma0);
        model.system().realize(state, SimTK::Stage::Acceleration);
        return detail::pointAcceleration(model, state, sys.point).norm() / unprojected.norm();
      };
      const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
      const Eigen::MatrixXd JJt = J * J.transpose();
      const double smax = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues()(0);
      const Eigen::MatrixXd N_plus = I - J.transpose() * JJt.ldlt().solve(J);
      const Eigen::MatrixXd N_dls =
          I - J.transpose() * (JJt + 1e-4 * smax * smax * Eigen::MatrixXd::Identity(m, m)).ldlt().solve(J);
      // Gravity is held by g; the rest of the acceleration at rest is round-off of Simbody's solve
      // and of the route's g, relative to |g| / |Gamma_0| as much as to Gamma_0 itself.
      const double tol = detail::dynamicsTolerance(osm) * (1.0 + g.norm() / gamma0.norm());
      const double lj = leak(*osm.N_T), lp = leak(N_plus), ld = leak(N_dls);
      leak_plus.push_back(lp);
      leak_dls.push_back(ld);
      for (auto* set : {&c.checks, &mine}) (*set)[0].record(lj, tol, at);
    }
    auto median = [](std::vector<double> v) {
      if (v.empty()) return 0.0;
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    auto smallest = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); };
    const double mlp = median(leak_plus), mld = median(leak_dls);
    for (auto* set : {&c.checks, &mine}) {
      if (leak_plus.empty()) continue;
      (*set)[1].record(mlp > 0 ? 1e-3 / mlp : std::numeric_limits<double>::infinity(), 1.0, sys.name + ", the median");
      (*set)[2].record(mld > 0 ? 1e-3 / mld : std::numeric_limits<double>::infinity(), 1.0, sys.name + ", the median");
    }
    char mp[48], md[48];
    std::snprintf(mp, sizeof mp, "%.3g (min %.2g)", mlp, smallest(leak_plus));
    std::snprintf(md, sizeof md, "%.3g (min %.2g)", mld, smallest(leak_dls));
    table << std::left << std::setw(18) << sys.name << std::right << std::setw(8) << samples.size() << std::setw(20) << mp
          << std::setw(20) << md;
    for (const auto& k : mine) table << std::setw(22) << detail::ratioText(k);
    table << "\n";
  }
  table << "(leak = |dxddot| / |J A^-1 Gamma_0|; checks: worst residual / tolerance)\n";
  c.pass = c.allChecksPass();
  c.details = table.str();
  c.evidence = std::to_string(total) + " configurations (nominal, " + std::to_string(options.samples) +
               " random, both limits, near zero on each system); " + detail::worstSummary(c);
  return c;
}

}  // namespace opspace::studies::paper
