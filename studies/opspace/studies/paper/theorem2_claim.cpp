// Claims "theorem2" and "mass_ratio" (§6, eq. 29): see claims.hpp.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <memory>
#include <iomanip>
#include <limits>
#include <sstream>

#include <opspace/analysis/reduced_effective_inertia.hpp>
#include <opspace/studies/paper/claims.hpp>
#include <opspace/studies/paper/detail/claim_format.hpp>

namespace opspace::studies::paper {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

Eigen::VectorXd ascending(const Eigen::MatrixXd& S) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly).eigenvalues();
}

Eigen::MatrixXd block(const Eigen::MatrixXd& M, const std::vector<int>& rows, const std::vector<int>& cols) {
  Eigen::MatrixXd out(rows.size(), cols.size());
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < cols.size(); ++j) out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = M(rows[i], cols[j]);
  return out;
}

enum Check { kEq29, kLoewner, kBlocks, kEquality };

std::vector<ClaimCheck> theorem2Checks() {
  return {
      {"eq29_eigenvalues",
       "max_k (lambda_k(Lambda) - lambda_k(Lambda_mini)) as the eigenvalues of the inverses, mini alone from its own "
       "URDF, against 64 n eps cond(A) max eig(Lambda^-1)"},
      {"loewner_order", "max(0, -lambda_min(Lambda^-1 - Lambda_mini^-1)) against the same"},
      {"mini_alone_matches_blocks",
       "max |Lambda_mini^-1 (own system) - J_m A_mm^-1 J_m^T (combined system)| / max |J_m A_mm^-1 J_m^T| against "
       "64 n eps cond(A)"},
      {"equality_case",
       "where the free-mini macro Jacobian Jt_M vanishes: max |Lambda^-1 - Lambda_mini^-1| / max eig(Lambda^-1) against "
       "64 n eps cond(A)"},
  };
}

/// One system at one mini mass scale over its samples; updates the claim's checks and returns
/// this row's, with the worst relative margin per k (eq. 29 numbering) for the table.
std::vector<ClaimCheck> evaluateSystem(const PaperImplementation& impl, const MacroMiniModel& mm, double scale,
                                       const ClaimOptions& options, std::vector<ClaimCheck>& checks, Eigen::VectorXd& worst_margin,
                                       long& mini_singular, long& total) {
  std::vector<ClaimCheck> mine = theorem2Checks();
  std::shared_ptr<const RobotModel> combined = mm.model;
  if (scale != 1.0) combined = std::make_shared<const RobotModel>(mm.model->withInertialEdit(scaleLinks(*mm.model, MacroMiniSystem::kMiniPrefix, scale)));
  const Model model(combined, {mm.shipped.operationalPoint()});
  const auto samples = claimSamples(*combined, &mm.shipped.nominal_q, options.samples, options.seed);
  const std::vector<int>& macro = mm.partition.macro;
  const std::vector<int>& mini = mm.partition.mini;
  char tag[32];
  std::snprintf(tag, sizeof tag, " x%g", scale);
  for (const auto& s : samples) {
    ++total;
    const std::string at = mm.shipped.name + (scale != 1.0 ? std::string(tag) : "") + ", " + s.label;
    auto both = [&](int i, double residual, double tolerance) {
      checks[i].record(residual, tolerance, at);
      mine[i].record(residual, tolerance, at);
    };
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv());
    const OperationalSpaceModel whole = impl.operational_space(model, s.q, zero);
    const OperationalSpaceModel alone = impl.mini_alone(mm, s.q, scale);
    const Eigen::MatrixXd& A = whole.joint.A;
    const int n = static_cast<int>(A.rows());
    const Eigen::VectorXd evA = ascending(A);
    const double cond_A = evA(n - 1) / evA(0);
    const Eigen::VectorXd mu = ascending(whole.Lambda_inv), mu_mini = ascending(alone.Lambda_inv);
    const double top = std::max(mu.maxCoeff(), mu_mini.maxCoeff());
    const double tol = 64.0 * n * kEps * cond_A;
    // eq. 29: the k-th largest eigenvalue of Lambda is 1 / mu(k-1) (mu ascending).
    double eq29 = 0;
    for (Eigen::Index k = 0; k < mu.size(); ++k) {
      eq29 = std::max(eq29, mu_mini(k) - mu(k));
      const double margin = mu(k) > 0 ? 1.0 - std::max(mu_mini(k), 0.0) / mu(k) : 0.0;
      worst_margin(k) = std::min(worst_margin(k), margin);
    }
    mini_singular += mu_mini(0) <= tol * top;
    both(kEq29, eq29 / top, tol);
    both(kLoewner, std::max(0.0, -ascending(whole.Lambda_inv - alone.Lambda_inv)(0)) / top, tol);
    // The mini alone against the combined system's blocks (with the macro locked).
    Eigen::MatrixXd J_m(whole.task.J.rows(), static_cast<Eigen::Index>(mini.size()));
    for (size_t j = 0; j < mini.size(); ++j) J_m.col(static_cast<Eigen::Index>(j)) = whole.task.J.col(mini[j]);
    const Eigen::MatrixXd blocks = J_m * block(A, mini, mini).llt().solve(J_m.transpose());
    both(kBlocks, (alone.Lambda_inv - blocks).cwiseAbs().maxCoeff() / std::max(blocks.cwiseAbs().maxCoeff(), 1e-300), tol);
    // The equality case, where the closed form says the macro adds nothing (Jt_M = 0).
    const ReducedInertiaCheck closed = checkReducedInertia(A, whole.task.J, macro, mini);
    if (closed.free_mini_jacobian_norm <= 64.0 * n * kEps * std::max(1.0, whole.task.J.cwiseAbs().maxCoeff()))
      both(kEquality, (whole.Lambda_inv - alone.Lambda_inv).cwiseAbs().maxCoeff() / top, tol);
  }
  return mine;
}

void tableHeader(std::ostringstream& table, const std::vector<ClaimCheck>& checks, const char* first) {
  table << std::left << std::setw(26) << first << std::right << std::setw(8) << "samples" << std::setw(8) << "mini-s.";
  for (const auto& k : checks) table << std::setw(27) << k.name;
  table << "   worst relative margin per k (eq. 29: k = 1 the largest eigenvalue)\n" << std::setw(42) << ""
        << "(worst residual / tolerance)\n";
}

void tableRow(std::ostringstream& table, const std::string& name, long samples, long mini_singular,
              const std::vector<ClaimCheck>& mine, const Eigen::VectorXd& worst_margin) {
  table << std::left << std::setw(26) << name << std::right << std::setw(8) << samples << std::setw(8) << mini_singular;
  for (const auto& k : mine) table << std::setw(27) << detail::ratioText(k);
  table << "   ";
  for (Eigen::Index k = 0; k < worst_margin.size(); ++k) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%sk=%ld %.2e", k ? ", " : "", static_cast<long>(k + 1), worst_margin(k));
    table << buf;
  }
  table << "\n";
}

ClaimResult theorem2Like(const PaperImplementation& impl, const ClaimOptions& options, const std::vector<double>& scales) {
  ClaimResult c;
  c.checks = theorem2Checks();
  std::ostringstream table;
  tableHeader(table, c.checks, scales.size() > 1 ? "system x mini mass" : "system");
  long total = 0;
  const SystemRegistry registry = claimRegistry(options);
  for (const auto& shipped : registry.macroMiniSystems()) {
    const MacroMiniModel mm = loadMacroMini(shipped);
    for (double scale : scales) {
      Eigen::VectorXd worst = Eigen::VectorXd::Constant(mm.shipped.operationalPoint().task.size(), std::numeric_limits<double>::infinity());
      long mini_singular = 0, before = total;
      const auto mine = evaluateSystem(impl, mm, scale, options, c.checks, worst, mini_singular, total);
      char name[64];
      std::snprintf(name, sizeof name, "%s x%g", shipped.name.c_str(), scale);
      tableRow(table, scales.size() > 1 ? std::string(name) : shipped.name, total - before, mini_singular, mine, worst);
    }
  }
  c.pass = c.allChecksPass();
  c.details = table.str();
  c.evidence = std::to_string(total) + " configurations; " + detail::worstSummary(c);
  return c;
}

}  // namespace

ClaimResult theorem2Claim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = theorem2Like(impl, options, {1.0});
  headed(c, "theorem2");
  c.command = "opspace paper (claim theorem2); opspace theorem2 --samples N";
  c.evidence = std::to_string(claimRegistry(options).macroMiniSystems().size()) + (options.systems_files.empty() ? " shipped" : "") + " systems: " + c.evidence;
  return c;
}

ClaimResult massRatioClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimOptions fewer = options;
  fewer.samples = std::max(1, options.samples / 4);
  ClaimResult c = theorem2Like(impl, fewer, massRatioScales());
  headed(c, "mass_ratio");
  c.command = "opspace paper (claim mass_ratio); opspace study run theorem2_mass_ratio";
  return c;
}

}  // namespace opspace::studies::paper
