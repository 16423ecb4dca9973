// Claim "theorem1" (§5.1, eqs. 19-21): see claims.hpp.

#include <Eigen/LU>

#include <iomanip>
#include <limits>
#include <sstream>

#include <opspace/analysis/dynamic_consistency.hpp>
#include <opspace/studies/paper/claims.hpp>
#include <opspace/studies/paper/detail/claim_format.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::studies::paper {

ClaimResult theorem1Claim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("theorem1");
  c.command = "opspace paper (claim theorem1); opspace theorem1 --samples N";
  c.checks = {
      {"generalized_inverse", "max |J Jbar - I| against 64 n eps cond(Lambda^-1)"},
      {"eq20_null_space", "||J A^-1 (I - J^T Jbar^T)||_2 / ||J A^-1||_2 (A^-1 by LU) against 64 n eps cond(Lambda^-1)"},
      {"minimum_energy",
       "|Jbar dx - dq*| / |dq*|, dq* the minimum of 1/2 dq^T A dq subject to J dq = dx (KKT, full-pivot LU), against "
       "64 n eps cond(Lambda^-1) cond(A)"},
      {"unique_inverse",
       "max |Jbar - A^-1 J^T (J A^-1 J^T)^-1| / max |A^-1 J^T (J A^-1 J^T)^-1|, the unique dynamically consistent "
       "inverse formed independently (LU), against 64 n eps cond(A) cond(Lambda^-1)"},
  };
  std::ostringstream table;
  table << std::left << std::setw(14) << "robot" << std::right << std::setw(6) << "n x m" << std::setw(8) << "samples"
        << std::setw(9) << "singular";
  for (const auto& k : c.checks) table << std::setw(21) << k.name;
  table << std::setw(14) << "eq20 of J+" << "\n" << std::setw(37) << "" << "(worst residual / tolerance; eq. 20 of the pseudo-inverse: the smallest)\n";
  long total = 0;
  const SystemRegistry registry = claimRegistry(options);
  for (const auto& robot : registry.robots()) {
    const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
    const OperationalPoint point = shippedPoint(robot);
    const Model api = Model::referencing(model, {point});
    std::vector<ClaimCheck> mine;
    for (const auto& k : c.checks) mine.push_back(ClaimCheck{k.name, k.what});
    long singular = 0;
    double pinv_leak = std::numeric_limits<double>::infinity();
    const auto samples = claimSamples(model, &robot.nominal_q, options.samples, options.seed);
    int index = 0;
    for (const auto& s : samples) {
      ++total;
      const std::string at = robot.name + ", " + s.label;
      const OperationalSpaceModel osm = impl.operational_space(api, s.q, Eigen::VectorXd::Zero(model.nv()));
      ++index;
      if (osm.singular || !osm.Lambda || !osm.Jbar) {
        ++singular;
        for (auto& k : c.checks) ++k.skipped;
        continue;
      }
      DynamicConsistencyOptions opt;
      opt.seed = options.seed + static_cast<unsigned>(index);
      const DynamicConsistencyReport r = checkDynamicConsistency(osm, opt);
      auto both = [&](int i, double residual, double tolerance) {
        c.checks[i].record(residual, tolerance, at);
        mine[i].record(residual, tolerance, at);
      };
      both(0, r.generalized_inverse, r.tolerance);
      both(1, r.eq20, r.tolerance);
      both(2, r.minimum_energy, r.energy_tolerance);
      // (checkDynamicConsistency's sampled uniqueness is built around this Jbar, so it would hold
      // for a wrong one: the claim compares Jbar with the unique inverse formed on its own.)
      const auto lu = osm.joint.A.partialPivLu();
      const Eigen::MatrixXd AinvJt = lu.solve(osm.task.J.transpose());
      const Eigen::MatrixXd reference = AinvJt * (osm.task.J * AinvJt).partialPivLu().inverse();
      both(3, (*osm.Jbar - reference).cwiseAbs().maxCoeff() / reference.cwiseAbs().maxCoeff(), r.energy_tolerance);
      if (r.n > r.m) pinv_leak = std::min(pinv_leak, r.eq20_pseudo_inverse);
    }
    table << std::left << std::setw(14) << robot.name << std::right << std::setw(6)
          << (std::to_string(model.nv()) + "x" + std::to_string(point.task.size())) << std::setw(8) << samples.size()
          << std::setw(9) << singular;
    for (const auto& k : mine) table << std::setw(21) << detail::ratioText(k);
    std::ostringstream leak;
    leak << std::setprecision(3) << pinv_leak;
    table << std::setw(14) << (std::isfinite(pinv_leak) ? leak.str() : std::string("(n = m)")) << "\n";
  }
  c.pass = c.allChecksPass();
  c.details = table.str();
  c.evidence = std::to_string(total) + " configurations of the shipped robots; " + detail::worstSummary(c);
  return c;
}

}  // namespace opspace::studies::paper
