#pragma once
// The paper's claims as library functions (issue #19), the evaluation `opspace paper` uses.
//
// Each claim gathers its evidence through the routes of a PaperImplementation and judges it
// against derived tolerances. `opspace paper` passes PaperImplementation::product(): the
// library's own routes. The mutation tests (tests/studies/test_paper_claims.cpp) pass named
// wrong implementations, built in the test code, through the same functions and expect the
// claim to FAIL, naming the check that catches each one; docs/studies.md lists them.
//
// What each claim checks (section numbers and equations of the paper):
//   identitiesClaim  (§3-5, eqs. 17-26) on every shipped robot, at its nominal configuration,
//                    seeded random ones, every joint at its lower and at its upper limit and
//                    near q = 0 (the stretched posture of most arms):
//                      J Jbar = I, N^T N^T = N^T, J A^-1 N^T = 0, each against
//                      64 n eps cond(Lambda^-1) (relative); Lambda (J A^-1 J^T) = I with A^-1 by
//                      LU; and eq. 22, Lambda xddot + mu + p = F under Gamma = J^T F, with xddot
//                      the point's acceleration as Simbody computes it (its body's station and
//                      angular accelerations: neither J nor Jdot qdot of the route under test),
//                      against 64 n eps cond(A) cond(Lambda^-1).
//   theorem1Claim    (§5.1, eqs. 19-21) on every shipped robot (analysis/dynamic_consistency):
//                      J Jbar = I and eq. 20 for Jbar, Jbar against the unique dynamically
//                      consistent inverse formed independently (A^-1 J^T (J A^-1 J^T)^-1 by LU),
//                      minimum kinetic energy against the KKT system.
//   invarianceClaim  (§3.2, eqs. 3, 4, 7) on the PUMA 560 and the Panda, for each of the five
//                    orientation representations:
//                      E against finite differences of x(R(q(t))) along q(t) = q + t qdot,
//                      Edot against finite differences of E along the same path, and eq. 3
//                      written in x, Lambda(x) xddot + mu(x) + p(x) = F, with xddot the second
//                      difference of x(R(q(t))) along q(t) = q + t qdot + t^2/2 qddot and qddot
//                      from Simbody's forward dynamics under Gamma = J^T F; x(R) is the
//                      representation's definition (OrientationRepresentation::fromRotation)
//                      and the positions come from Simbody's frame kinematics, not from J.
//                      Plus the section 3.2 comparisons of analysis/representation_invariance,
//                      which run the library's own routes (no hook reaches them).
//   theorem2Claim    (§6, eq. 29) on every shipped macro/mini system, the mini alone built as
//                    its own system from its own URDF (PaperImplementation::mini_alone), at the
//                    nominal, random, limit and near-zero configurations:
//                      eq. 29, lambda_k(Lambda) <= lambda_k(Lambda_mini) for every k, and the
//                      Loewner order Lambda^-1 - Lambda_mini^-1 >= 0, both against
//                      64 n eps cond(A) max eig(Lambda^-1); the mini alone against the blocks
//                      J_m A_mm^-1 J_m^T of the combined system (the composition is the
//                      mini's own description); and the equality case, Lambda = Lambda_mini
//                      wherever the free-mini macro Jacobian Jt_M vanishes (xy_on_xy).
//   massRatioClaim   the same checks with the mini's masses scaled by 0.01 .. 100 in both the
//                    combined system and the mini alone.
//   theorem3Claim    (§7, eqs. 33-36) on every shipped multi-arm closed chain, at the nominal
//                    object pose and seeded poses around it with random velocities: the
//                    additive model Lambda_L + sum Lambda_i (and mu, p), each arm's terms from
//                    PaperImplementation::operational_space on the arm alone at the object's
//                    point and the object's from PaperImplementation::object_terms, against
//                    Simbody's constrained dynamics of the closed chain
//                    (analysis/augmented_object), within 1e-11 max(1, cond(Lambda_+)).
//   ellipsesClaim    (§4) the translational inertia ellipsoids over the grids of the figures
//                    (planar 2R over q1, q2; PUMA 560 wrist point over q2, q3), each principal
//                    axis (m_k, u_k) from PaperImplementation::inertia_ellipsoid:
//                      the planar 2R's Lambda against its closed form (A and J of a 2R written
//                      out, the parameters read from its URDF); twice the kinetic energy Simbody
//                      computes for the joint motion qdot = A^-1 J^T F_k, F_k = m_k u_k (the
//                      smallest-energy motion whose translational velocity is u_k) against m_k;
//                      and that motion's velocity from Simbody's kinematics against u_k; all
//                      against 64 n eps cond(A) cond(Lambda^-1).
//   anisotropyClaim  (§5.3) on the planar 2R (q2 -> 0) and the PUMA 560's elbow (q3 -> q3*,
//                    found by minimizing sigma_min(J)), along 13 distances 1e-5 .. 1e-2 rad:
//                      the effective mass along the singular direction, 1 / (u^T Lambda^-1 u),
//                      against sigma_min(J): a least-squares log-log slope of -2 within 0.05;
//                      and the task inertia orthogonal to it, (U_perp^T Lambda^-1 U_perp)^-1,
//                      bounded: each of its eigenvalues varies by less than 50 % along the path
//                      (while the singular mass grows by six decades).
//   pandaLambdaClaim (§3, §5.1) the Panda's 6-D Lambda as the kinetic-energy metric of its task, at
//                    the nominal, random, limit and near-zero configurations with a random task
//                    velocity xdot:
//                      1/2 xdot^T Lambda xdot against Simbody's kinetic energy of qdot = Jbar xdot;
//                      that motion's velocity from Simbody's kinematics against xdot; and its
//                      minimality: Simbody's kinetic energy of qdot + (I - Jbar J) z for random z
//                      (relative sizes 1e-4 .. 1) never below it; all against
//                      64 n eps cond(A) cond(Lambda^-1).
//   trackingClaim    (§4, eq. 15) studies/scenarios/puma_track_circle.toml: the PUMA 560 tracks a
//                    6-D circle under the unified motion controller (CVODE, the product's own
//                    closed loop through PaperImplementation::controller):
//                      the run completes; the position error after 2 s within 1e-4 m.
//                    Every control claim also checks within_limits: its run (joint stops and
//                    effort saturation on, as in every shipped scenario) clamped no torque and
//                    put no joint past a position limit at any servo tick; the evidence says
//                    where it did.
//   singularityClaim (§5.3) studies/scenarios/puma_elbow_stretch.toml: the singularity-
//                    consistent controller carries the PUMA through its elbow singularity:
//                      the run completes; the elbow factor s changes sign; the torque step per
//                      servo tick within 1 N m; the error orthogonal to the singular direction
//                      within 1e-3 m.
//   dextrousClaim    (§6.1, eqs. 30-32) studies/scenarios/planar_macro_mini_circle.toml, run with
//                    its coordination and without it (k_dextrous = k_limit = 0, the plain
//                    redundant controller), judged over the whole run:
//                      both runs complete; the task error with coordination within
//                      2 e_without(t) + 1e-4 m at every sample (the coordination does not
//                      disturb the task); the mean mini deviation from q* with coordination
//                      below half of it without; the deviation at the end within 0.05 of the
//                      half-range; the coordinated run within its limits (the uncoordinated
//                      run's clamped torques and stops are reported, not judged).
//   augmentedClaim   (§7, eq. 38) studies/scenarios/dual_planar_carry.toml: two arms carry the
//                    object on the real closed chain:
//                      the run completes; the object's tracking error after 1 s within 1e-4;
//                      the welds' position error within 1e-8; the tension error after 0.5 s
//                      within 0.01 N.
//   leakageClaim     (§5.1, eqs. 24-26) on the Panda (7 joints, 6-D task) and the planar 3R on
//                    3R (6 joints, planar task), at the nominal, random, limit and near-zero
//                    configurations, at rest with gravity held (Gamma = g + N^T Gamma_0, Gamma_0
//                    random), the task's acceleration from Simbody's forward dynamics (the
//                    point's station and angular accelerations), as a fraction of what
//                    Gamma_0 would do unprojected, |J A^-1 Gamma_0|:
//                      with the route's N^T, within 64 n eps cond(A) cond(Lambda^-1) (1 + |g| /
//                      |Gamma_0|); with the kinematic projector of J+ and with that of damped
//                      least squares (rho = 0.01 sigma_max(J)), a median over each system's
//                      configurations of at least 1e-3: the measurement can see a leak, and these
//                      inverses have one (one random Gamma_0 in 400 leaked only 7.6e-4 through J+).
//   forceClaim       (§4, eq. 16) studies/scenarios/panda_press_sweep.toml: the Panda presses a
//                    frictionless compliant table (10 N, a step to 20 N at 1.5 s) while it
//                    sweeps an 8 cm circle in 0.8 s (about 0.6 m/s); run four times: the sweep
//                    and the same press standing still (radius 0), each with decoupling and with
//                    the comparison controller (no dynamic decoupling: constant Lambda^, no mu^):
//                      all complete; with decoupling, the normal force of the sweep within
//                      0.05 N of the still press's at every sample (the force loop does not
//                      see the motion); the motion error after the ramp within 2e-3 m; without
//                      decoupling the sweep's force deviates from its still press's by at least
//                      0.5 N (the motion is fast enough for decoupling to matter); the sweep
//                      within its limits.
//   twoRateClaim     (§4, Fig. 4) studies/scenarios/panda_track_circle.toml: the Panda tracks a
//                    6-D circle under a 1 kHz servo, the dynamic parameters at single rate, at
//                    1 kHz through the two-rate path, and at 200, 100, 50 and 20 Hz (the servo
//                    applies the held configuration-only coefficients to the measured qdot):
//                      all complete; at 1 kHz the two-rate path is the single-rate controller
//                      (errors within 1e-9 m); at 100 Hz the error from t = 1 s (the ramp ends
//                      at 0.5 s) within 1e-3 m; the excess of the worst error over single rate
//                      grows first-order in the parameter period (log-log slope within 1 +-
//                      0.25: the staleness is that of the configuration, paced by its rate of
//                      change); every run within its limits. The claim does not tell factored
//                      from held velocity terms (at this speed they differ by 1-2 % of the
//                      error); test_control TwoRateServo.* checks the factoring.
// A check holds when every evaluated sample's residual is within its tolerance and at least
// one sample was evaluated (a singular sample is counted, not judged).

#include <Eigen/Core>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <opspace/systems/system_registry.hpp>

#include <opspace/analysis/inertia_ellipsoid.hpp>
#include <opspace/analysis/singularity_analysis.hpp>
#include <opspace/dynamics/augmented_object_model.hpp>
#include <opspace/dynamics/operational_point.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/dynamics/orientation_representation.hpp>
#include <opspace/dynamics/task_coordinates.hpp>
#include <opspace/model.hpp>
#include <opspace/model/robot_model.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/control/controller.hpp>
#include <opspace/studies/scenario_simulation.hpp>

#include <filesystem>
#include <memory>

namespace opspace::studies::paper {

/// One judged check of a claim: the worst residual over the samples, as a ratio to its
/// tolerance (<= 1 holds), and where it occurred.
struct ClaimCheck {
  ClaimCheck() = default;
  ClaimCheck(std::string name_, std::string what_) : name(std::move(name_)), what(std::move(what_)) {}
  std::string name;        ///< e.g. "eq22_forward_dynamics"
  std::string what;        ///< one line: what is compared with what
  long evaluated = 0, failed = 0, skipped = 0;  ///< skipped: singular samples
  double worst_ratio = 0;  ///< max residual / tolerance (+inf for a non-finite residual)
  double worst_residual = 0, tolerance_at_worst = 0;
  std::string worst_at;    ///< "panda, sample 3 (random)"
  std::vector<double> ratios;  ///< every judged sample's residual / tolerance, in order (the figures)
  bool pass() const { return evaluated > 0 && failed == 0; }
  /// Records one sample; a negative or non-finite residual, or a tolerance that is not finite and
  /// positive, fails.
  void record(double residual, double tolerance, const std::string& at);
};

struct ClaimResult {
  std::string id, section, statement;
  bool pass = false;
  std::string evidence;  ///< one sentence for the report's table
  std::string command;   ///< how to reproduce it
  std::string details;   ///< a console table (the report's code block)
  std::vector<ClaimCheck> checks;
  std::vector<std::string> figures;  ///< relative to the paper folder
  const ClaimCheck* check(const std::string& name) const;  ///< nullptr if absent
  /// True when every check holds (the verdict of every claim).
  bool allChecksPass() const;
  /// The names of the checks that failed, "a, b".
  std::string failedChecks() const;
};

/// The routes a claim evaluates. product() holds the library's own; a test replaces one with a
/// wrong implementation to show that the claim catches it.
struct PaperImplementation {
  /// The operational-space model of the model's first point at (q, qdot): A, b, g, J,
  /// Jdot qdot, Lambda, Jbar, N^T, mu, p (product: opspace::compute).
  using OperationalSpace =
      std::function<OperationalSpaceModel(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot)>;
  /// The task in orientation coordinates from the basic model (product: computeTaskCoordinates):
  /// x, xdot, E, E^+, Edot, J = E J_o, Jdot qdot, Lambda(x), mu(x), p(x).
  using TaskCoordinatesRoute = std::function<void(const OperationalSpaceModel& basic, const OperationalPoint& point,
                                                  const Eigen::VectorXd& qdot, const OrientationRepresentation& rep,
                                                  const Eigen::VectorXd* reference, TaskCoordinates& out)>;
  /// The mini of a macro/mini system alone, as its own system: its operational-space model at
  /// the mini's coordinates of the combined q (product: the mini's own URDF with its base welded
  /// at the mount frame's pose at q, miniAloneAt, every moving link's mass and inertia times
  /// mini_mass_scale).
  using MiniAloneRoute =
      std::function<OperationalSpaceModel(const MacroMiniModel& mm, const Eigen::VectorXd& q, double mini_mass_scale)>;
  /// A held object's own terms Lambda_L, mu_L, p_L at its operational point (product:
  /// rigidObjectTerms, the closed form of a uniform box).
  using ObjectTerms = std::function<OperationalTerms(const HeldObject& object, const Eigen::Matrix3d& R, const Eigen::Vector3d& w,
                                                     const Eigen::Vector3d& gravity, const TaskSelection& task)>;
  /// The translational inertia ellipsoid of an operational-space model (product:
  /// translationalInertiaEllipsoid, analysis/inertia_ellipsoid).
  using Ellipsoid = std::function<InertiaEllipsoid(const OperationalSpaceModel& osm, const TaskSelection& task)>;
  /// The effective mass along the singular direction of J and the task inertia orthogonal to
  /// it (product: singularInertia, analysis/singularity_analysis).
  using SingularInertiaRoute = std::function<SingularInertia(const OperationalSpaceModel& osm)>;
  /// The controller of a control claim's scenario run (`run` names it: "tracking",
  /// "singularity", "dextrous", "dextrous_uncoordinated", "augmented", "force", "force_still",
  /// "force_undecoupled", "force_still_undecoupled", "two_rate_single", "two_rate_1000",
  /// "two_rate_<Hz>"). Product: the scenario's
  /// own controller, sim.controller(). A test returns a wrong one, e.g. one wrapping it.
  using ControllerRoute = std::function<std::shared_ptr<Controller>(const std::string& run, ScenarioSimulation& sim)>;
  OperationalSpace operational_space;
  TaskCoordinatesRoute task_coordinates;
  MiniAloneRoute mini_alone;
  ObjectTerms object_terms;
  Ellipsoid inertia_ellipsoid;
  SingularInertiaRoute singular_inertia;
  ControllerRoute controller;
  static PaperImplementation product();
};

struct ClaimOptions {
  int samples = 20;             ///< seeded random configurations per robot (besides the fixed ones)
  unsigned seed = 20261217u;
  int grid = 8;                 ///< points per axis of the ellipse grids
  bool full = false;            ///< control claims: the scenarios' own durations (else shortened)
  /// Control claims: the folder their runs are written to (one subfolder per run, which must
  /// not exist); empty: a temporary folder, removed after the claim has read it.
  std::filesystem::path scenario_folder;
  /// User registries (docs/systems.md): their robots join the identities and Theorem 1 claims,
  /// their macro/mini systems Theorem 2 and the mass ratio, their multi-arm systems Theorem 3.
  std::vector<std::string> systems_files;
};

/// The shipped robots and systems plus those of options.systems_files.
SystemRegistry claimRegistry(const ClaimOptions& options);

ClaimResult identitiesClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult theorem1Claim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult invarianceClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult theorem2Claim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult massRatioClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult theorem3Claim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult ellipsesClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult anisotropyClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult pandaLambdaClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult trackingClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult singularityClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult dextrousClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult augmentedClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult leakageClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult forceClaim(const PaperImplementation& impl, const ClaimOptions& options);
ClaimResult twoRateClaim(const PaperImplementation& impl, const ClaimOptions& options);
/// The parameter rates (Hz) of the two-rate claim's fit, besides single rate and 1 kHz.
const std::vector<double>& twoRateParameterRates();

/// Every claim `opspace paper` reports, in its order: the id and the function. The mutation
/// tests check that each has at least one named wrong implementation that fails it.
struct RegisteredClaim {
  std::string id, section, statement;  ///< the claim's heading, as its ClaimResult carries it
  std::function<ClaimResult(const PaperImplementation&, const ClaimOptions&)> evaluate;
};
const std::vector<RegisteredClaim>& registeredClaims();
/// The registered claim `id`; throws std::invalid_argument for an unknown one.
const RegisteredClaim& registeredClaim(const std::string& id);
/// Sets c's id, section and statement from the registry (the one place they are written).
void headed(ClaimResult& c, const std::string& id);
ClaimResult headedClaim(const std::string& id);

/// The mass factors of the mass-ratio claim: every mini link's mass and inertia times these.
const std::vector<double>& massRatioScales();
/// The InertialEdit that multiplies every moving link of `model` whose name starts with
/// `prefix` ("mini/" in a composed system, "" for the mini alone) by `scale`.
InertialEdit scaleLinks(const RobotModel& model, const std::string& prefix, double scale);

/// The configurations a claim visits on `model`: its nominal one (if given), `random` seeded
/// uniform ones inside the limits, every joint at its lower and at its upper limit, and q = 0
/// moved by 1e-3 rad (near the stretched posture of most arms). Labels say which is which.
struct ClaimSample {
  Eigen::VectorXd q, qdot;
  std::string label;  ///< "nominal", "random 3", "lower limits", "upper limits", "near zero"
};
/// A shipped robot's operational point as its registry gives it (tip, point, task).
OperationalPoint shippedPoint(const ShippedRobot& robot);

std::vector<ClaimSample> claimSamples(const RobotModel& model, const Eigen::VectorXd* nominal, int random, unsigned seed);

}  // namespace opspace::studies::paper
