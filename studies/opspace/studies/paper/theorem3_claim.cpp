// Claim "theorem3" (§7, eqs. 33-36): see claims.hpp.

#include <Eigen/Geometry>

#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>
#include <stdexcept>

#include <opspace/analysis/augmented_object.hpp>
#include <opspace/studies/paper/claims.hpp>
#include <opspace/studies/paper/detail/claim_format.hpp>
#include <opspace/systems/multi_arm_systems.hpp>

namespace opspace::studies::paper {

ClaimResult theorem3Claim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("theorem3");
  c.command = "opspace paper (claim theorem3); opspace theorem3 --samples N";
  const std::string against = "against 1e-11 max(1, cond(Lambda_+))";
  c.checks = {
      {"lambda_sum", "max |Lambda_L + sum Lambda_i - Lambda_+| / max |Lambda_+|, Lambda_+ from the closed chain's "
                     "constrained accelerations under unit wrenches, " + against},
      {"mu_sum", "max |mu_L + sum mu_i - mu_+| / max(|mu_+|, 1e-3 |Lambda_+|), mu_+ from the accelerations at the "
                 "state's velocities, " + against},
      {"p_sum", "max |p_L + sum p_i - p_+| / max |p_+|, p_+ from the accelerations under gravity at rest, " + against},
  };
  AdditiveRoute route;
  route.object_terms = impl.object_terms;
  route.arm_model = [&impl](const RobotModel& arm, const OperationalPoint& point, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& qdot) {
    return impl.operational_space(Model::referencing(arm, {point}), q, qdot);
  };
  std::ostringstream table;
  table << std::left << std::setw(18) << "system" << std::right << std::setw(6) << "arms" << std::setw(8) << "poses"
        << std::setw(12) << "unreached" << std::setw(14) << "singular arm";
  for (const auto& k : c.checks) table << std::setw(14) << k.name;
  table << "\n" << std::setw(58) << "" << "(worst residual / tolerance)\n";
  long total = 0;
  std::mt19937 rng(options.seed);
  auto uni = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  const SystemRegistry registry = claimRegistry(options);
  for (const auto& shipped : registry.multiArmSystems()) {
    const AugmentedObjectAnalysis analysis(shipped.spec, shipped.task, shipped.gravity);
    const RobotModel& model = analysis.model();
    MultiArmSpec spec = shipped.spec;
    const Eigen::VectorXd q_nominal = assembleMultiArm(model, analysis.system(), spec, shipped.R_WO, shipped.p_WO);
    for (size_t k = 0; k < spec.arms.size(); ++k) {  // the other poses start from the nominal assembly
      const std::vector<int> idx = armCoordinates(model, analysis.system(), k);
      for (size_t i = 0; i < idx.size(); ++i) spec.arms[k].q_guess(static_cast<Eigen::Index>(i)) = q_nominal(idx[i]);
    }
    std::vector<ClaimCheck> mine;
    for (const auto& k : c.checks) mine.push_back(ClaimCheck{k.name, k.what});
    long unreached = 0, singular = 0;
    const bool planar = shipped.spec.object.planar;
    const int poses = 1 + options.samples;
    for (int k = 0; k < poses; ++k) {
      ++total;
      Eigen::Vector3d dp = Eigen::Vector3d::Zero(), rot = Eigen::Vector3d::Zero();
      if (k > 0) {
        dp = Eigen::Vector3d(uni(-0.1, 0.1), uni(-0.1, 0.1), planar ? 0.0 : uni(-0.05, 0.05));
        rot = Eigen::Vector3d(planar ? 0.0 : uni(-0.2, 0.2), planar ? 0.0 : uni(-0.2, 0.2), uni(-0.3, 0.3));
      }
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(rot(2), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rot(1), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(rot(0), Eigen::Vector3d::UnitX())).toRotationMatrix() * shipped.R_WO;
      Eigen::VectorXd qdot(model.nv());
      for (Eigen::Index i = 0; i < qdot.size(); ++i) qdot(i) = uni(-1.0, 1.0);
      Eigen::VectorXd q;
      try {
        q = k == 0 ? q_nominal : assembleMultiArm(model, analysis.system(), spec, R, shipped.p_WO + dp);
      } catch (const std::runtime_error&) {
        ++unreached;
        continue;
      }
      const AugmentedObjectReport r = analysis.at(q, qdot, route);
      const std::string at = shipped.name + ", " + (k == 0 ? std::string("nominal pose") : "pose " + std::to_string(k));
      if (r.singular_arm) {
        ++singular;
        for (auto& x : c.checks) ++x.skipped;
        continue;
      }
      const double tol = 1e-11 * std::max(1.0, r.cond_Lambda);
      const double errors[] = {r.lambda_error, r.mu_error, r.p_error};
      for (int i = 0; i < 3; ++i) {
        c.checks[i].record(errors[i], tol, at);
        mine[i].record(errors[i], tol, at);
      }
    }
    table << std::left << std::setw(18) << shipped.name << std::right << std::setw(6) << shipped.spec.arms.size() << std::setw(8)
          << poses << std::setw(12) << unreached << std::setw(14) << singular;
    for (const auto& k : mine) table << std::setw(14) << detail::ratioText(k);
    table << "\n";
  }
  c.pass = c.allChecksPass();
  c.details = table.str();
  c.evidence = std::to_string(total) + " object poses of the " + std::string(options.systems_files.empty() ? "shipped " : "") + "closed chains; " + detail::worstSummary(c);
  return c;
}

}  // namespace opspace::studies::paper
