#pragma once
// The quantities a parametric study records per sample (issue #9), registered by name. Each
// one declares its CSV columns and fills its values from the operational-space model at the
// sample's configuration. Adding a quantity is one entry in sweepQuantities().
//
//   tip_position         x, y, z of the operational point (base frame)
//   lambda_eigenvalues   the eigenvalues of Lambda (ascending; +inf where Lambda^-1 is singular)
//   condition_number     cond(Lambda), sigma_min and sigma_max of J
//   effective_mass       1 / (u^T Lambda^-1 u) for each [record] direction (a pure force
//                        along u; the direction must lie in the task's force rows)
//   ellipsoid_axes       the translational inertia ellipsoid: the eigen-decomposition of the
//                        force-row block of Lambda^-1; per axis the mass 1/mu and its unit
//                        direction (base frame), largest mass first, and the anisotropy
//                        m_max / m_min
//   singularity_measures sigma_min / sigma_max of J, the measure of analyzeJacobian, and the
//                        singularity factors (closed forms where they describe the task, the signed sigma_min)
//   theorem1_residuals   Theorem 1 (eqs. 19-21) by checkDynamicConsistency: J Jbar = I, the
//                        eq. 20 residual of Jbar and of the usual alternatives J+ and DLS, the
//                        minimum-energy check, passed (singular = 1 and +inf where Jbar is
//                        undefined)
//   theorem2_margin      macro/mini systems: Theorem 2 (eq. 29) by checkReducedInertia: the
//                        relative margin per k, the worst, the Loewner minimum, holds
//   theorem3_margin      multi-arm closed chains: Theorem 3 (eqs. 33-36) by
//                        AugmentedObjectAnalysis, the additive model against Simbody's
//                        constrained dynamics: reached, cond(Lambda_+), the relative Lambda, mu
//                        and p differences, the tolerance, the weld error, holds (an unreachable
//                        pose: reached = 0, +inf errors, holds = 0)
// No value is ever NaN (the runner refuses a NaN and names the sample and the column).

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <opspace/dynamics/operational_space_model.hpp>

namespace opspace {

struct AugmentedObjectReport;
class SingularityModel;

/// What a quantity needs: the operational-space model of an arm or a macro/mini system, a
/// macro/mini partition, or a multi-arm closed chain's Theorem 3 report.
enum class SweepSystem { Model, MacroMini, MultiArm };

struct SweepContext {
  const OperationalSpaceModel* osm;                ///< nullptr for multi-arm systems
  const OperationalPoint& point;
  const Eigen::VectorXd& q;
  const std::vector<Eigen::Vector3d>& directions;  ///< unit, base frame (effective_mass)
  const std::vector<int>* macro = nullptr;         ///< macro/mini partition (theorem2_margin)
  const std::vector<int>* mini = nullptr;
  /// The robot's singularity factors for this task: the closed forms where they describe it and
  /// the numeric sigma_min (nullptr: none).
  const SingularityModel* singularities = nullptr;
  const AugmentedObjectReport* theorem3 = nullptr; ///< multi-arm: the report (nullptr: pose not reached)
  bool multi_arm = false;
};

struct SweepQuantity {
  std::string name, description;
  SweepSystem needs = SweepSystem::Model;
  /// The column names (they may depend on the task size and the directions).
  std::function<std::vector<std::string>(const SweepContext&)> columns;
  /// Appends exactly columns(ctx).size() values.
  std::function<void(const SweepContext&, std::vector<double>&)> evaluate;
};

const std::vector<SweepQuantity>& sweepQuantities();
const SweepQuantity* findSweepQuantity(const std::string& name);  ///< nullptr if unknown
std::string quantityNamesList();                                  ///< "a, b, c"

/// Throws std::invalid_argument when the quantity cannot be recorded for this task (e.g. a
/// direction outside the task's force rows, or ellipsoid axes of an orientation-only task).
void checkSweepQuantity(const SweepQuantity& quantity, const SweepContext& ctx);

}  // namespace opspace
