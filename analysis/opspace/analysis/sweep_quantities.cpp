#include <opspace/analysis/sweep_quantities.hpp>
#include <opspace/analysis/inertia_ellipsoid.hpp>
#include <opspace/errors.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opspace/analysis/augmented_object.hpp>
#include <opspace/analysis/dynamic_consistency.hpp>
#include <opspace/analysis/reduced_effective_inertia.hpp>
#include <opspace/dynamics/singularity_measures.hpp>

namespace opspace {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The task-row embedding of a base-frame direction (zero on the rotation rows); throws if part
// of it lies outside the task's force rows.
Eigen::VectorXd taskDirection(const TaskSelection& task, const Eigen::Vector3d& d) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(task.size());
  double covered = 0;
  for (int r = 0; r < task.size(); ++r) {
    const int row = task.rows[static_cast<size_t>(r)];
    if (row < 3) {
      u(r) = d(row);
      covered += d(row) * d(row);
    }
  }
  if (std::abs(covered - d.squaredNorm()) > 1e-12)
    throw BadInput("effective_mass: the direction [" + std::to_string(d(0)) + ", " + std::to_string(d(1)) + ", " +
                                std::to_string(d(2)) + "] leaves the task's force rows (" + task.describe() + ")");
  return u;
}

std::vector<std::string> numbered(const std::string& stem, long n, const std::string& suffix = "") {
  std::vector<std::string> out;
  for (long k = 1; k <= n; ++k) out.push_back(stem + std::to_string(k) + suffix);
  return out;
}

std::vector<SweepQuantity> makeRegistry() {
  std::vector<SweepQuantity> q;
  q.push_back({"tip_position", "x, y, z of the operational point (base frame)", SweepSystem::Model,
               [](const SweepContext&) { return std::vector<std::string>{"x", "y", "z"}; },
               [](const SweepContext& c, std::vector<double>& out) {
                 for (int i = 0; i < 3; ++i) out.push_back(c.osm->task.p_BP(i));
               }});
  q.push_back({"lambda_eigenvalues", "the eigenvalues of Lambda, ascending (+inf where Lambda^-1 is singular)", SweepSystem::Model,
               [](const SweepContext& c) { return numbered("lambda_", c.point.task.size()); },
               [](const SweepContext& c, std::vector<double>& out) {
                 const Eigen::VectorXd& mu = c.osm->Lambda_inv_eigenvalues;  // ascending
                 const double tol = 1e-12 * std::max(mu.maxCoeff(), 0.0);
                 for (Eigen::Index k = mu.size() - 1; k >= 0; --k) out.push_back(mu(k) > tol ? 1.0 / mu(k) : kInf);
               }});
  q.push_back({"condition_number", "cond(Lambda), sigma_min and sigma_max of J", SweepSystem::Model,
               [](const SweepContext&) { return std::vector<std::string>{"cond_lambda", "sigma_min_J", "sigma_max_J"}; },
               [](const SweepContext& c, std::vector<double>& out) {
                 const JacobianSvd svd = analyzeJacobianValues(c.osm->task.J);
                 out.push_back(c.osm->cond_Lambda_inv);
                 out.push_back(svd.sigma(svd.sigma.size() - 1));
                 out.push_back(svd.sigma(0));
               }});
  q.push_back({"effective_mass", "1 / (u^T Lambda^-1 u) along each [record] direction", SweepSystem::Model,
               [](const SweepContext& c) { return numbered("effective_mass_", static_cast<long>(c.directions.size())); },
               [](const SweepContext& c, std::vector<double>& out) {
                 for (const auto& d : c.directions) out.push_back(effectiveMass(c.osm->Lambda_inv, taskDirection(c.point.task, d)));
               }});
  q.push_back({"ellipsoid_axes", "the translational inertia ellipsoid: per axis the mass and its direction, and the anisotropy", SweepSystem::Model,
               [](const SweepContext& c) {
                 std::vector<std::string> cols;
                 const long d = static_cast<long>(forceRows(c.point.task).size());
                 for (long k = 1; k <= d; ++k)
                   for (const char* s : {"_mass", "_x", "_y", "_z"}) cols.push_back("axis_" + std::to_string(k) + s);
                 cols.push_back("mass_anisotropy");
                 return cols;
               },
               [](const SweepContext& c, std::vector<double>& out) {
                 const InertiaEllipsoid e = translationalInertiaEllipsoid(*c.osm, c.point.task);
                 for (Eigen::Index k = 0; k < e.mass.size(); ++k) {
                   out.push_back(e.mass(k));
                   for (int i = 0; i < 3; ++i) out.push_back(e.directions(i, k));
                 }
                 out.push_back(e.anisotropy);
               }});
  q.push_back({"singularity_measures", "sigma_min / sigma_max of J, the Jacobian measure, the singularity factors (closed forms, signed sigma_min)", SweepSystem::Model,
               [](const SweepContext& c) {
                 std::vector<std::string> cols{"sigma_ratio_J", "jacobian_measure"};
                 if (c.singularities)
                   for (const auto& n : c.singularities->factorNames()) cols.push_back("factor_" + n);
                 return cols;
               },
               [](const SweepContext& c, std::vector<double>& out) {
                 const JacobianSvd svd = analyzeJacobianValues(c.osm->task.J);
                 out.push_back(svd.sigma(0) > 0 ? svd.sigma(svd.sigma.size() - 1) / svd.sigma(0) : 0.0);
                 out.push_back(svd.measure);
                 if (c.singularities)
                   for (const auto& f : c.singularities->evaluate(c.q).factors) out.push_back(f.value);
               }});
  q.push_back({"theorem1_residuals", "Theorem 1 (eqs. 19-21): J Jbar = I, the eq. 20 residual of Jbar, of J+ and of DLS, passed", SweepSystem::Model,
               [](const SweepContext&) {
                 return std::vector<std::string>{"singular", "generalized_inverse", "eq20_jbar", "eq20_pseudo_inverse", "eq20_damped",
                                                 "minimum_energy", "tolerance", "passed"};
               },
               [](const SweepContext& c, std::vector<double>& out) {
                 if (c.osm->singular || !c.osm->Lambda) {  // Jbar is not defined there
                   out.push_back(1.0);
                   for (int i = 0; i < 6; ++i) out.push_back(kInf);
                   out.push_back(0.0);
                   return;
                 }
                 DynamicConsistencyOptions o;
                 o.uniqueness_samples = 4;
                 const DynamicConsistencyReport r = checkDynamicConsistency(*c.osm, o);
                 out.push_back(0.0);
                 out.push_back(r.generalized_inverse);
                 out.push_back(r.eq20);
                 out.push_back(r.eq20_pseudo_inverse);
                 out.push_back(r.eq20_damped);
                 out.push_back(r.minimum_energy);
                 out.push_back(r.tolerance);
                 out.push_back(r.passed() ? 1.0 : 0.0);
               }});
  q.push_back({"theorem2_margin", "Theorem 2 (eq. 29): relative margins, the worst, the Loewner minimum, holds", SweepSystem::MacroMini,
               [](const SweepContext& c) {
                 std::vector<std::string> cols = numbered("relative_margin_", c.point.task.size());
                 for (const char* s : {"worst_margin", "worst_k", "loewner_min", "mini_singular", "holds"}) cols.push_back(s);
                 return cols;
               },
               [](const SweepContext& c, std::vector<double>& out) {
                 const ReducedInertiaCheck r = checkReducedInertia(c.osm->joint.A, c.osm->task.J, *c.macro, *c.mini);
                 for (Eigen::Index k = 0; k < r.relative_margin.size(); ++k) out.push_back(r.relative_margin(k));
                 out.push_back(r.worst_margin);
                 out.push_back(r.worst_k);
                 out.push_back(r.loewner_min);
                 out.push_back(r.mini_singular ? 1.0 : 0.0);
                 out.push_back(r.holds ? 1.0 : 0.0);
               }});
  q.push_back({"theorem3_margin", "Theorem 3 (eqs. 33-36): the additive augmented object against Simbody's constrained dynamics",
               SweepSystem::MultiArm,
               [](const SweepContext&) {
                 return std::vector<std::string>{"reached", "cond_lambda_plus", "lambda_error", "mu_error", "p_error",
                                                 "tolerance", "constraint_error", "holds"};
               },
               [](const SweepContext& c, std::vector<double>& out) {
                 if (!c.theorem3) {
                   out.push_back(0.0);
                   for (int i = 0; i < 6; ++i) out.push_back(kInf);
                   out.push_back(0.0);
                   return;
                 }
                 const AugmentedObjectReport& r = *c.theorem3;
                 const double tol = 1e-11 * std::max(1.0, r.cond_Lambda);  // as opspace theorem3
                 out.push_back(1.0);
                 out.push_back(r.cond_Lambda);
                 out.push_back(r.lambda_error);
                 out.push_back(r.mu_error);
                 out.push_back(r.p_error);
                 out.push_back(tol);
                 out.push_back(r.constraint_error);
                 out.push_back(r.lambda_error <= tol && r.mu_error <= tol && r.p_error <= tol && !r.singular_arm ? 1.0 : 0.0);
               }});
  return q;
}

}  // namespace

const std::vector<SweepQuantity>& sweepQuantities() {
  static const std::vector<SweepQuantity> registry = makeRegistry();
  return registry;
}

const SweepQuantity* findSweepQuantity(const std::string& name) {
  for (const auto& q : sweepQuantities())
    if (q.name == name) return &q;
  return nullptr;
}

std::string quantityNamesList() {
  std::string s;
  for (const auto& q : sweepQuantities()) s += (s.empty() ? "" : ", ") + q.name;
  return s;
}

void checkSweepQuantity(const SweepQuantity& quantity, const SweepContext& ctx) {
  if (quantity.needs == SweepSystem::MultiArm && !ctx.multi_arm)
    throw BadInput(quantity.name + ": needs a multi-arm system");
  if (quantity.needs != SweepSystem::MultiArm && ctx.multi_arm)
    throw BadInput(quantity.name + ": not available for a multi-arm system (record theorem3_margin)");
  if (quantity.name == "effective_mass")
    for (const auto& d : ctx.directions) taskDirection(ctx.point.task, d);
  if (quantity.name == "ellipsoid_axes" && forceRows(ctx.point.task).empty())
    throw BadInput("ellipsoid_axes: the task " + ctx.point.task.describe() + " has no force rows");
  if (quantity.needs == SweepSystem::MacroMini && (!ctx.macro || !ctx.mini))
    throw BadInput(quantity.name + ": needs a macro/mini system");
}

}  // namespace opspace
