// What the claims share: the judged check, the product's routes, the sampled configurations.

#include <opspace/studies/paper/claims.hpp>
#include <opspace/analysis/sampling_ranges.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include <opspace/compute.hpp>
#include <stdexcept>
#include <opspace/data.hpp>

namespace opspace::studies::paper {

void ClaimCheck::record(double residual, double tolerance, const std::string& at) {
  ++evaluated;
  // A residual is a size: a negative one is a sign error somewhere, never a pass.
  const bool finite = std::isfinite(residual) && residual >= 0 && std::isfinite(tolerance) && tolerance > 0;
  const double ratio = finite ? residual / tolerance : std::numeric_limits<double>::infinity();
  if (!(ratio <= 1.0)) ++failed;
  ratios.push_back(ratio);
  if (evaluated == 1 || !(ratio <= worst_ratio)) {
    worst_ratio = ratio;
    worst_residual = residual;
    tolerance_at_worst = tolerance;
    worst_at = at;
  }
}

const ClaimCheck* ClaimResult::check(const std::string& name) const {
  for (const auto& c : checks)
    if (c.name == name) return &c;
  return nullptr;
}

bool ClaimResult::allChecksPass() const {
  for (const auto& c : checks)
    if (!c.pass()) return false;
  return true;
}

OperationalPoint shippedPoint(const ShippedRobot& robot) {
  OperationalPoint point;
  point.link = robot.tip;
  point.p_L = robot.point;
  point.task = TaskSelection::parse(robot.task);
  return point;
}

std::string ClaimResult::failedChecks() const {
  std::string out;
  for (const auto& c : checks)
    if (!c.pass()) out += (out.empty() ? "" : ", ") + c.name;
  return out;
}

PaperImplementation PaperImplementation::product() {
  PaperImplementation impl;
  impl.operational_space = [](const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
    Data data(model);
    compute(model, data, q, qdot);
    return data.result(0);
  };
  impl.task_coordinates = [](const OperationalSpaceModel& basic, const OperationalPoint& point, const Eigen::VectorXd& qdot,
                             const OrientationRepresentation& rep, const Eigen::VectorXd* reference, TaskCoordinates& out) {
    computeTaskCoordinates(basic, point, qdot, rep, out, reference);
  };
  impl.mini_alone = [](const MacroMiniModel& mm, const Eigen::VectorXd& q, double mini_mass_scale) {
    opspace::MiniAlone alone = miniAloneAt(mm, q);
    auto robot = std::make_shared<const RobotModel>(
        mini_mass_scale == 1.0 ? std::move(alone.model) : alone.model.withInertialEdit(scaleLinks(alone.model, "", mini_mass_scale)));
    const Model model(robot, {mm.shipped.miniPoint()});
    Data data(model);
    compute(model, data, alone.q, Eigen::VectorXd::Zero(model.nv()));
    return data.result(0);
  };
  impl.object_terms = rigidObjectTerms;
  impl.inertia_ellipsoid = translationalInertiaEllipsoid;
  impl.singular_inertia = [](const OperationalSpaceModel& osm) { return singularInertia(osm); };
  impl.controller = [](const std::string& /*run*/, ScenarioSimulation& sim) { return sim.controller(); };
  return impl;
}

const std::vector<RegisteredClaim>& registeredClaims() {
  // Each claim's id, section and statement live here only: the claim functions take them from
  // this table (headedClaim), and `opspace paper` names a claim that raised an error with them.
  static const std::vector<RegisteredClaim> claims = {
      {"identities", "3-5",
       "The operational-space model of every shipped robot satisfies its identities (eqs. 17-26) and eq. 22 against Simbody's forward dynamics",
       identitiesClaim},
      {"theorem1", "5.1",
       "Theorem 1: Jbar = A^-1 J^T Lambda is the dynamically consistent inverse, and the only one",
       theorem1Claim},
      {"invariance", "3.2",
       "Lambda, mu and p in orientation coordinates x (eqs. 3, 4, 7): E and Edot against finite differences of x(R), and eq. 3 in x against Simbody's forward dynamics (PUMA 560 and Panda, five representations)",
       invarianceClaim},
      {"theorem2", "6",
       "Theorem 2 (eq. 29): the macro/mini system's effective inertia never exceeds the mini's alone (the mini built as its own system)",
       theorem2Claim},
      {"mass_ratio", "6",
       "Theorem 2 holds at every mini/macro mass ratio (mini masses x0.01 .. x100, in the system and in the mini alone)",
       massRatioClaim},
      {"theorem3", "7",
       "Theorem 3 (eqs. 33-36): the augmented object's Lambda, mu and p are the sums of the parts, against Simbody's constrained dynamics",
       theorem3Claim},
      {"ellipses", "4",
       "Inertia ellipses and ellipsoids over the workspace (planar 2R, PUMA 560): the principal masses are the kinetic energy of the principal motions, and the planar 2R's Lambda is its closed form",
       ellipsesClaim},
      {"anisotropy", "5.3",
       "Near a singularity the effective mass along the singular direction grows like 1/sigma_min^2, while the mass orthogonal to it stays bounded (planar 2R, PUMA 560 elbow)",
       anisotropyClaim},
      {"panda_lambda", "3, 5.1",
       "The Panda's 6-D Lambda is the kinetic-energy metric of its task: 1/2 xdot^T Lambda xdot is the smallest kinetic energy of a joint motion with task velocity xdot, reached by qdot = Jbar xdot (Simbody's kinetic energy)",
       pandaLambdaClaim},
      {"tracking", "4",
       "Unified motion control (eq. 15): the PUMA tracks a 6-D circle",
       trackingClaim},
      {"singularity", "5.3",
       "The singularity-consistent controller carries the PUMA through its elbow singularity",
       singularityClaim},
      {"dextrous", "6.1",
       "Dextrous dynamic coordination (eqs. 30-32) keeps the mini near its dextrous posture without disturbing the task",
       dextrousClaim},
      {"augmented", "7",
       "Augmented-object control (eq. 38) on the real closed chain: unit-mass tracking, regulated squeeze, welds held",
       augmentedClaim},
      {"leakage", "5.1",
       "Null-space torques leave the task alone only through the dynamically consistent inverse: N^T = I - J^T Jbar^T leaks nothing into the task acceleration (Simbody's forward dynamics), while the projectors of J+ and of damped least squares leak (Panda, planar 3R on 3R)",
       leakageClaim},
      {"force", "4",
       "Unified motion and force control (eq. 16): with dynamic decoupling the force loop does not see the motion",
       forceClaim},
      {"two_rate", "4",
       "The two-rate servo (Fig. 4): dynamic parameters paced by the rate of configuration changes, not the servo's",
       twoRateClaim},
  };
  return claims;
}

const RegisteredClaim& registeredClaim(const std::string& id) {
  for (const auto& c : registeredClaims())
    if (c.id == id) return c;
  throw std::invalid_argument("no registered paper claim '" + id + "'");
}

void headed(ClaimResult& c, const std::string& id) {
  const RegisteredClaim& r = registeredClaim(id);
  c.id = r.id;
  c.section = r.section;
  c.statement = r.statement;
}

ClaimResult headedClaim(const std::string& id) {
  ClaimResult c;
  headed(c, id);
  return c;
}

InertialEdit scaleLinks(const RobotModel& model, const std::string& prefix, double scale) {
  InertialEdit edit;
  for (const std::string& link : model.linkNames())
    if (model.linkFrame(link).body != 0 && link.rfind(prefix, 0) == 0)  // links fixed to the base carry no dynamics
      edit.link_scales.emplace_back(link, scale);
  return edit;
}

const std::vector<double>& massRatioScales() {
  static const std::vector<double> scales = {0.01, 0.1, 1.0, 10.0, 100.0};
  return scales;
}

std::vector<ClaimSample> claimSamples(const RobotModel& model, const Eigen::VectorXd* nominal, int random, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  // The joint limits with the study rules for placeholder, over-a-turn and zero-width ones
  // (a user's system in `paper --systems` may have them).
  const SamplingRanges ranges = samplingRanges(model);
  const int n = model.nq();
  auto lower = [&](int i) { return ranges.lo(i); };
  auto upper = [&](int i) { return ranges.hi(i); };
  auto velocity = [&] {
    Eigen::VectorXd v(model.nv());
    for (int i = 0; i < model.nv(); ++i) v(i) = unit(rng);  // rad/s or m/s: the Coriolis terms matter
    return v;
  };
  std::vector<ClaimSample> out;
  if (nominal) out.push_back({*nominal, velocity(), "nominal"});
  for (int k = 0; k < random; ++k) {
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) q(i) = lower(i) + (upper(i) - lower(i)) * 0.5 * (1.0 + unit(rng));
    out.push_back({q, velocity(), "random " + std::to_string(k)});
  }
  Eigen::VectorXd at_lo(n), at_hi(n), near_zero(n);
  for (int i = 0; i < n; ++i) {
    at_lo(i) = lower(i);
    at_hi(i) = upper(i);
    near_zero(i) = std::clamp(1e-3 * (i % 2 ? -1.0 : 1.0), lower(i), upper(i));
  }
  out.push_back({at_lo, velocity(), "lower limits"});
  out.push_back({at_hi, velocity(), "upper limits"});
  out.push_back({near_zero, velocity(), "near zero"});
  return out;
}

}  // namespace opspace::studies::paper

namespace opspace::studies::paper {

SystemRegistry claimRegistry(const ClaimOptions& options) { return SystemRegistry::withFiles(options.systems_files); }

}  // namespace opspace::studies::paper
