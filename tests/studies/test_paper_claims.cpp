// The paper's claims (studies/opspace/studies/paper) hold with the library's routes and FAIL
// with named wrong implementations (mutations), through the same functions `opspace paper`
// evaluates. Each mutation is built here, in test code; the product has no switch for it. Each
// test also names the checks that must catch the mutation, and that the others still hold, so
// that a claim cannot pass or fail for a reason other than the one under test.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include <opspace/compute.hpp>
#include <opspace/data.hpp>
#include <opspace/model/inertial_edit.hpp>
#include <opspace/studies/paper/claims.hpp>
#include "mutation_registry.hpp"

namespace opspace::studies::paper {
namespace {

ClaimOptions fewSamples() {
  ClaimOptions o;
  o.samples = 4;
  return o;
}

// ---- the mutations ---------------------------------------------------------------------------

/// Jbar replaced by the kinematic pseudo-inverse J+ = J^T (J J^T)^-1 everywhere it is used: N^T,
/// mu and p are formed from it as a consistent (but wrong) implementation would.
PaperImplementation jbarIsPseudoInverse() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.operational_space;
  impl.operational_space = [product](const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
    OperationalSpaceModel osm = product(model, q, qdot);
    if (!osm.Lambda) return osm;
    const Eigen::MatrixXd& J = osm.task.J;
    const Eigen::MatrixXd Jplus = J.transpose() * (J * J.transpose()).inverse();
    osm.Jbar = Jplus;
    osm.N_T = Eigen::MatrixXd::Identity(J.cols(), J.cols()) - J.transpose() * Jplus.transpose();
    osm.mu = Jplus.transpose() * osm.joint.b - *osm.Lambda * osm.task.Jdot_qdot;
    osm.p = Jplus.transpose() * osm.joint.g;
    return osm;
  };
  return impl;
}

/// One link's mass and inertia 5 % too large in the operational-space route only (Simbody's
/// forward dynamics keeps the URDF's): the link carried by the second moving joint.
PaperImplementation linkMassOff5PercentInOneRoute() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.operational_space;
  struct Cache {
    std::mutex lock;
    std::map<std::string, std::shared_ptr<const RobotModel>> edited;  // by URDF source
  };
  auto cache = std::make_shared<Cache>();
  impl.operational_space = [product, cache](const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
    std::shared_ptr<const RobotModel> robot;
    {
      std::lock_guard<std::mutex> guard(cache->lock);
      auto& slot = cache->edited[model.robot().source()];
      if (!slot) {
        std::string link;
        int moving = 0;
        for (const auto& j : model.robot().joints())
          if (j.nu > 0 && ++moving == 2) link = j.child_link;
        InertialEdit edit;
        edit.link_scales = {{link, 1.05}};
        slot = std::make_shared<const RobotModel>(model.robot().withInertialEdit(edit));
      }
      robot = slot;
    }
    const Model wrong(robot, model.points());  // the caller's points and task, the edited masses
    return product(wrong, q, qdot);
  };
  return impl;
}

/// mu without the centrifugal and Coriolis forces: mu = -Lambda Jdot qdot (b dropped).
PaperImplementation muWithoutCoriolis() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.operational_space;
  impl.operational_space = [product](const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
    OperationalSpaceModel osm = product(model, q, qdot);
    if (osm.Lambda) osm.mu = -*osm.Lambda * osm.task.Jdot_qdot;
    return osm;
  };
  return impl;
}

/// Jdot qdot dropped everywhere it is used, consistently: task.Jdot_qdot = 0 and mu = Jbar^T b.
PaperImplementation jdotQdotDropped() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.operational_space;
  impl.operational_space = [product](const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
    OperationalSpaceModel osm = product(model, q, qdot);
    osm.task.Jdot_qdot.setZero();
    osm.task.Jdot_qdot_o.setZero();
    if (osm.Jbar) osm.mu = osm.Jbar->transpose() * osm.joint.b;
    return osm;
  };
  return impl;
}

/// The model of a point 5 cm off the one asked for (along the link's z axis): J, Jdot qdot,
/// Lambda, mu and p all consistent, for the wrong point.
PaperImplementation pointFiveCentimetresOff() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.operational_space;
  impl.operational_space = [product](const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
    OperationalPoint off = model.point(0);
    off.p_L += Eigen::Vector3d(0, 0, 0.05);
    return product(model.withPoints({off}), q, qdot);
  };
  return impl;
}

/// Rebuilds the coordinate quantities of `tc` from its (changed) E and Edot, as an
/// implementation holding that E would: xdot, J, Jdot qdot, E^+, Lambda(x), mu(x), p(x) (eq. 7).
void reassembleFromE(const OperationalSpaceModel& basic, const Eigen::VectorXd& qdot, TaskCoordinates& tc) {
  const Eigen::MatrixXd& E = *tc.E;
  const Eigen::VectorXd theta = basic.task.J * qdot;
  tc.xdot = E * theta;
  tc.J = E * basic.task.J;
  tc.Jdot_qdot = *tc.E_dot * theta + E * basic.task.Jdot_qdot;
  tc.E_plus = E.completeOrthogonalDecomposition().pseudoInverse();  // E^-1 for the minimal sets
  if (basic.Lambda && basic.mu && basic.p) {
    const Eigen::MatrixXd& Ep = tc.E_plus;
    tc.Lambda = Ep.transpose() * *basic.Lambda * Ep;
    tc.mu = Ep.transpose() * *basic.mu - *tc.Lambda * (*tc.E_dot * theta);
    tc.p = Ep.transpose() * *basic.p;
  }
}

/// E with one wrong entry: the orientation block's first row, second column, off by 0.05.
PaperImplementation orientationEWithOneWrongEntry() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.task_coordinates;
  impl.task_coordinates = [product](const OperationalSpaceModel& basic, const OperationalPoint& point, const Eigen::VectorXd& qdot,
                                    const OrientationRepresentation& rep, const Eigen::VectorXd* reference, TaskCoordinates& tc) {
    product(basic, point, qdot, rep, reference, tc);
    if (!tc.E) return;
    const int k = rotationBlock(point.task);
    (*tc.E)(k, k + 1) += 0.05;
    reassembleFromE(basic, qdot, tc);
  };
  return impl;
}

/// Edot dropped (taken as zero): Jdot qdot = E J_o_dot qdot and mu(x) = E^+T mu_o.
PaperImplementation orientationEdotDropped() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.task_coordinates;
  impl.task_coordinates = [product](const OperationalSpaceModel& basic, const OperationalPoint& point, const Eigen::VectorXd& qdot,
                                    const OrientationRepresentation& rep, const Eigen::VectorXd* reference, TaskCoordinates& tc) {
    product(basic, point, qdot, rep, reference, tc);
    if (!tc.E_dot) return;
    tc.E_dot->setZero();
    reassembleFromE(basic, qdot, tc);
  };
  return impl;
}

/// A composition error: the mini's link masses and inertias 50 % high inside the composed
/// macro/mini system (the mini alone keeps its own URDF).
PaperImplementation miniMassesHighInTheComposedSystem() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.operational_space;
  impl.operational_space = [product](const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
    const InertialEdit edit = scaleLinks(model.robot(), MacroMiniSystem::kMiniPrefix, 1.5);
    if (edit.link_scales.empty()) return product(model, q, qdot);  // not a composed system
    return product(model.withInertialEdit(edit), q, qdot);
  };
  return impl;
}

/// The mini alone taken from the combined system's blocks, J_m A_mm^-1 J_m^T (the evaluation
/// before issue #19), on top of the composition error above.
PaperImplementation miniAloneFromTheBlocksOfAWrongComposition() {
  PaperImplementation impl = miniMassesHighInTheComposedSystem();
  const auto combined = impl.operational_space;
  impl.mini_alone = [combined](const MacroMiniModel& mm, const Eigen::VectorXd& q, double scale) {
    std::shared_ptr<const RobotModel> robot = mm.model;
    if (scale != 1.0) robot = std::make_shared<const RobotModel>(mm.model->withInertialEdit(scaleLinks(*mm.model, MacroMiniSystem::kMiniPrefix, scale)));
    const OperationalSpaceModel whole = combined(Model(robot, {mm.shipped.operationalPoint()}), q, Eigen::VectorXd::Zero(mm.model->nv()));
    const std::vector<int>& mini = mm.partition.mini;
    Eigen::MatrixXd J_m(whole.task.J.rows(), static_cast<Eigen::Index>(mini.size())), A_mm(mini.size(), mini.size());
    for (size_t j = 0; j < mini.size(); ++j) {
      J_m.col(static_cast<Eigen::Index>(j)) = whole.task.J.col(mini[j]);
      for (size_t i = 0; i < mini.size(); ++i) A_mm(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = whole.joint.A(mini[i], mini[j]);
    }
    OperationalSpaceModel alone;
    alone.Lambda_inv = J_m * A_mm.llt().solve(J_m.transpose());
    return alone;
  };
  return impl;
}

/// The mass-ratio sweep scales the mini in the composed system but not the mini alone.
PaperImplementation miniAloneIgnoresTheMassScale() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.mini_alone;
  impl.mini_alone = [product](const MacroMiniModel& mm, const Eigen::VectorXd& q, double) { return product(mm, q, 1.0); };
  return impl;
}

/// The object's own terms formed at its centre instead of at the operational point P.
PaperImplementation objectTermsAtItsCentreNotAtThePoint() {
  PaperImplementation impl = PaperImplementation::product();
  impl.object_terms = [](const HeldObject& object, const Eigen::Matrix3d& R, const Eigen::Vector3d& w, const Eigen::Vector3d& g,
                         const TaskSelection& task) {
    HeldObject at_centre = object;
    at_centre.point = Eigen::Vector3d::Zero();
    return rigidObjectTerms(at_centre, R, w, g, task);
  };
  return impl;
}

/// Each arm's Lambda_i, mu_i, p_i at its tip frame instead of at the object's point (the grasp
/// offset forgotten).
PaperImplementation armTermsAtTheirTipsNotAtThePoint() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.operational_space;
  impl.operational_space = [product](const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
    OperationalPoint tip = model.point(0);
    tip.p_L = Eigen::Vector3d::Zero();
    return product(model.withPoints({tip}), q, qdot);
  };
  return impl;
}

/// The object's gravity term left out (p_L = 0).
PaperImplementation objectWithoutGravity() {
  PaperImplementation impl = PaperImplementation::product();
  impl.object_terms = [](const HeldObject& object, const Eigen::Matrix3d& R, const Eigen::Vector3d& w, const Eigen::Vector3d& g,
                         const TaskSelection& task) {
    OperationalTerms t = rigidObjectTerms(object, R, w, g, task);
    t.p.setZero();
    return t;
  };
  return impl;
}

/// The ellipsoid's masses taken as the eigenvalues of (Lambda^-1)_vv instead of their inverses.
PaperImplementation ellipsoidMassesNotInverted() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.inertia_ellipsoid;
  impl.inertia_ellipsoid = [product](const OperationalSpaceModel& osm, const TaskSelection& task) {
    InertiaEllipsoid e = product(osm, task);
    e.mass = e.mass.cwiseInverse();
    return e;
  };
  return impl;
}

/// The ellipsoid's directions permuted (axis k given the direction of axis k + 1).
PaperImplementation ellipsoidDirectionsShuffled() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.inertia_ellipsoid;
  impl.inertia_ellipsoid = [product](const OperationalSpaceModel& osm, const TaskSelection& task) {
    InertiaEllipsoid e = product(osm, task);
    const Eigen::Index d = e.mass.size();
    Eigen::MatrixXd t = e.task_directions, b = e.directions;
    for (Eigen::Index k = 0; k < d; ++k) {
      e.task_directions.col(k) = t.col((k + 1) % d);
      e.directions.col(k) = b.col((k + 1) % d);
    }
    return e;
  };
  return impl;
}

/// A regularized model: Lambda^-1 = J A^-1 J^T + rho^2 I with rho^2 = 1e-6 max |Lambda^-1| (what
/// an implementation that damps everywhere would report).
PaperImplementation lambdaInverseDampedEverywhere() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.operational_space;
  impl.operational_space = [product](const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
    OperationalSpaceModel osm = product(model, q, qdot);
    const double rho2 = 1e-6 * osm.Lambda_inv.cwiseAbs().maxCoeff();
    osm.Lambda_inv += rho2 * Eigen::MatrixXd::Identity(osm.Lambda_inv.rows(), osm.Lambda_inv.cols());
    return osm;
  };
  return impl;
}

/// The orthogonal inertia over all of J's left singular vectors (leftCols(m) for leftCols(m - 1)):
/// the singular direction is not removed. (Taking the block U_perp^T Lambda U_perp of Lambda
/// instead of inverting the block of Lambda^-1 is not a mutation this claim can see: Lambda^-1's
/// null vector tends to u, and that block stays bounded too.)
PaperImplementation orthogonalMassKeepsTheSingularDirection() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.singular_inertia;
  impl.singular_inertia = [product](const OperationalSpaceModel& osm) {
    SingularInertia si = product(osm);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(osm.task.J, Eigen::ComputeFullU);
    const Eigen::MatrixXd Lperp = (svd.matrixU().transpose() * osm.Lambda_inv * svd.matrixU()).inverse();
    si.lambda_perp_eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (Lperp + Lperp.transpose())).eigenvalues();
    return si;
  };
  return impl;
}

// ---- the judged check itself -----------------------------------------------------------------

TEST(ClaimCheck, HoldsOnlyWithinItsToleranceAndWhenSomethingWasJudged) {
  ClaimCheck k{"k", "a check"};
  EXPECT_FALSE(k.pass()) << "nothing judged is not a pass";
  k.record(1e-3, 1e-2, "a");
  EXPECT_TRUE(k.pass());
  EXPECT_DOUBLE_EQ(k.worst_ratio, 0.1);
  k.record(2e-2, 1e-2, "b");
  EXPECT_FALSE(k.pass());
  EXPECT_EQ(k.worst_at, "b");
  ClaimCheck nan{"nan", ""};
  nan.record(std::numeric_limits<double>::quiet_NaN(), 1.0, "x");
  EXPECT_FALSE(nan.pass()) << "a NaN residual must fail";
  ClaimCheck zero_tol{"zero", ""};
  zero_tol.record(0.0, 0.0, "x");
  EXPECT_FALSE(zero_tol.pass()) << "a zero tolerance is not a tolerance";
}

// ---- identities (eqs. 17-26, eq. 22) ---------------------------------------------------------

TEST(PaperClaims, IdentitiesHoldWithTheLibrary) {
  const ClaimResult r = identitiesClaim(PaperImplementation::product(), fewSamples());
  EXPECT_TRUE(r.pass) << r.evidence;
  expectEveryCheckJudged(r);
  // The tolerance is not so loose that anything passes: the worst sample uses a small part of it.
  EXPECT_LT(r.check("eq22_forward_dynamics")->worst_ratio, 0.1) << r.evidence;
}

CLAIM_MUTATION_TEST("identities", IdentitiesFailWhenJbarIsThePseudoInverse) {
  const ClaimResult r = identitiesClaim(jbarIsPseudoInverse(), fewSamples());
  EXPECT_FALSE(r.pass);
  // J J+ = I and (N^T)^2 = N^T hold for J+ too: they alone could not tell.
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"J_Ainv_NT_zero", "eq22_forward_dynamics"})) << r.evidence;
}

CLAIM_MUTATION_TEST("identities", IdentitiesFailWhenOneLinkMassIsOff5PercentInOneRoute) {
  const ClaimResult r = identitiesClaim(linkMassOff5PercentInOneRoute(), fewSamples());
  EXPECT_FALSE(r.pass);
  // Every identity holds for a consistent but wrong A: only eq. 22 against Simbody sees it.
  EXPECT_EQ(failedSet(r), std::set<std::string>{"eq22_forward_dynamics"}) << r.evidence;
}

CLAIM_MUTATION_TEST("identities", IdentitiesFailWhenMuDropsTheCoriolisForces) {
  const ClaimResult r = identitiesClaim(muWithoutCoriolis(), fewSamples());
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), std::set<std::string>{"eq22_forward_dynamics"}) << r.evidence;
}

CLAIM_MUTATION_TEST("identities", IdentitiesFailWhenJdotQdotIsDroppedConsistently) {
  // Before eq. 22 measured the point's acceleration in Simbody, xddot = J qddot + Jdot qdot took
  // Jdot qdot from the route under test and this mutation passed every check.
  const ClaimResult r = identitiesClaim(jdotQdotDropped(), fewSamples());
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), std::set<std::string>{"eq22_forward_dynamics"}) << r.evidence;
}

CLAIM_MUTATION_TEST("identities", IdentitiesFailWhenThePointIsFiveCentimetresOff) {
  const ClaimResult r = identitiesClaim(pointFiveCentimetresOff(), fewSamples());
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), std::set<std::string>{"eq22_forward_dynamics"}) << r.evidence;
}

// ---- Theorem 1 (eqs. 19-21) ------------------------------------------------------------------

TEST(PaperClaims, Theorem1HoldsWithTheLibrary) {
  const ClaimResult r = theorem1Claim(PaperImplementation::product(), fewSamples());
  EXPECT_TRUE(r.pass) << r.evidence;
  expectEveryCheckJudged(r);
}

CLAIM_MUTATION_TEST("theorem1", Theorem1FailsWhenJbarIsThePseudoInverse) {
  const ClaimResult r = theorem1Claim(jbarIsPseudoInverse(), fewSamples());
  EXPECT_FALSE(r.pass);
  const auto failed = failedSet(r);
  EXPECT_EQ(failed, (std::set<std::string>{"eq20_null_space", "minimum_energy", "unique_inverse"})) << r.evidence;
}

// ---- representation invariance (eqs. 3, 4, 7) ------------------------------------------------

TEST(PaperClaims, InvarianceHoldsWithTheLibrary) {
  const ClaimResult r = invarianceClaim(PaperImplementation::product(), fewSamples());
  EXPECT_TRUE(r.pass) << r.evidence << "\n" << r.details;
  expectEveryCheckJudged(r);
}

CLAIM_MUTATION_TEST("invariance", InvarianceFailsWhenEHasOneWrongEntry) {
  const ClaimResult r = invarianceClaim(orientationEWithOneWrongEntry(), fewSamples());
  EXPECT_FALSE(r.pass);
  // The section 3.2 comparisons run the library's own routes (no hook: they cannot see a mutation);
  // the checks that take E from the route under test catch it.
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"E_finite_differences", "eq3_forward_dynamics"})) << r.evidence;
}

CLAIM_MUTATION_TEST("invariance", InvarianceFailsWhenEdotIsDropped) {
  const ClaimResult r = invarianceClaim(orientationEdotDropped(), fewSamples());
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"Edot_finite_differences", "eq3_forward_dynamics"})) << r.evidence;
}

// ---- Theorem 2 (eq. 29) and the mass ratio ---------------------------------------------------

TEST(PaperClaims, Theorem2HoldsWithTheMiniAsItsOwnSystem) {
  const ClaimResult r = theorem2Claim(PaperImplementation::product(), fewSamples());
  EXPECT_TRUE(r.pass) << r.evidence << "\n" << r.details;
  expectEveryCheckJudged(r);
  EXPECT_GT(r.check("equality_case")->evaluated, 0) << "xy_on_xy is the equality case";
}

CLAIM_MUTATION_TEST("theorem2", Theorem2FailsWhenTheComposedSystemCarriesAHeavierMini) {
  const ClaimResult r = theorem2Claim(miniMassesHighInTheComposedSystem(), fewSamples());
  EXPECT_FALSE(r.pass);
  // xy_on_xy: Lambda = 1.5 Lambda_mini, so even eq. 29 fails there.
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"eq29_eigenvalues", "loewner_order", "mini_alone_matches_blocks", "equality_case"}))
      << r.evidence;
}

CLAIM_MUTATION_TEST("theorem2", Theorem2FromTheCombinedBlocksCannotSeeAWrongComposition) {
  // Why the mini alone is its own system: from the blocks of the same (wrong) model, eq. 29 and
  // the Loewner order hold for any positive-definite A, and this evaluation passes.
  const ClaimResult r = theorem2Claim(miniAloneFromTheBlocksOfAWrongComposition(), fewSamples());
  EXPECT_TRUE(r.pass) << r.evidence;
}

TEST(PaperClaims, MassRatioHoldsWithTheLibrary) {
  const ClaimResult r = massRatioClaim(PaperImplementation::product(), fewSamples());
  EXPECT_TRUE(r.pass) << r.evidence << "\n" << r.details;
  expectEveryCheckJudged(r);
}

CLAIM_MUTATION_TEST("mass_ratio", MassRatioFailsWhenTheMiniAloneIgnoresTheScale) {
  const ClaimResult r = massRatioClaim(miniAloneIgnoresTheMassScale(), fewSamples());
  EXPECT_FALSE(r.pass);
  // x100 in the system, x1 alone.
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"eq29_eigenvalues", "loewner_order", "mini_alone_matches_blocks", "equality_case"}))
      << r.evidence;
}

CLAIM_MUTATION_TEST("mass_ratio", MassRatioFailsWhenTheComposedSystemCarriesAHeavierMini) {
  const ClaimResult r = massRatioClaim(miniMassesHighInTheComposedSystem(), fewSamples());
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"eq29_eigenvalues", "loewner_order", "mini_alone_matches_blocks", "equality_case"}))
      << r.evidence;
}

// ---- Theorem 3 (eqs. 33-36) ------------------------------------------------------------------

TEST(PaperClaims, Theorem3HoldsWithTheLibrary) {
  const ClaimResult r = theorem3Claim(PaperImplementation::product(), fewSamples());
  EXPECT_TRUE(r.pass) << r.evidence << "\n" << r.details;
  expectEveryCheckJudged(r);
}

CLAIM_MUTATION_TEST("theorem3", Theorem3FailsWhenTheObjectTermsAreAtItsCentre) {
  const ClaimResult r = theorem3Claim(objectTermsAtItsCentreNotAtThePoint(), fewSamples());
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"lambda_sum", "mu_sum", "p_sum"})) << r.evidence;
  EXPECT_NE(r.check("lambda_sum")->worst_at.find("three_planar_3r"), std::string::npos)
      << "the only shipped object whose point is off its centre: " << r.evidence;
}

CLAIM_MUTATION_TEST("theorem3", Theorem3FailsWhenTheArmTermsAreAtTheirTips) {
  const ClaimResult r = theorem3Claim(armTermsAtTheirTipsNotAtThePoint(), fewSamples());
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"lambda_sum", "mu_sum", "p_sum"})) << r.evidence;
}

CLAIM_MUTATION_TEST("theorem3", Theorem3FailsWhenTheObjectHasNoGravity) {
  const ClaimResult r = theorem3Claim(objectWithoutGravity(), fewSamples());
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), std::set<std::string>{"p_sum"}) << r.evidence;
}

// ---- inertia ellipses (section 4) ------------------------------------------------------------

TEST(PaperClaims, EllipsesHoldWithTheLibrary) {
  ClaimOptions o = fewSamples();
  o.grid = 4;
  const ClaimResult r = ellipsesClaim(PaperImplementation::product(), o);
  EXPECT_TRUE(r.pass) << r.evidence << "\n" << r.details;
  expectEveryCheckJudged(r);
}

CLAIM_MUTATION_TEST("ellipses", EllipsesFailWhenTheMassesAreNotInverted) {
  ClaimOptions o = fewSamples();
  o.grid = 4;
  const ClaimResult r = ellipsesClaim(ellipsoidMassesNotInverted(), o);
  EXPECT_FALSE(r.pass);
  // The motion F = m_k u_k then has the wrong energy and the wrong speed; Lambda itself is right.
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"kinetic_energy", "principal_velocity"})) << r.evidence;
}

CLAIM_MUTATION_TEST("ellipses", EllipsesFailWhenTheDirectionsAreShuffled) {
  ClaimOptions o = fewSamples();
  o.grid = 4;
  const ClaimResult r = ellipsesClaim(ellipsoidDirectionsShuffled(), o);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"kinetic_energy", "principal_velocity"})) << r.evidence;
}

CLAIM_MUTATION_TEST("ellipses", EllipsesFailWhenOneLinkMassIsOff5PercentInOneRoute) {
  ClaimOptions o = fewSamples();
  o.grid = 4;
  const ClaimResult r = ellipsesClaim(linkMassOff5PercentInOneRoute(), o);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"closed_form_2r", "kinetic_energy"})) << r.evidence;
}

// ---- anisotropy near a singularity (section 5.3) ----------------------------------------------

TEST(PaperClaims, AnisotropyHoldsWithTheLibrary) {
  const ClaimResult r = anisotropyClaim(PaperImplementation::product(), fewSamples());
  EXPECT_TRUE(r.pass) << r.evidence << "\n" << r.details;
  expectEveryCheckJudged(r);
  // Both paths approach their singularity over three decades of sigma_min.
  EXPECT_NE(r.details.find("planar_2r"), std::string::npos);
  EXPECT_NE(r.details.find("puma560"), std::string::npos);
}

CLAIM_MUTATION_TEST("anisotropy", AnisotropyFailsWhenLambdaInverseIsDampedEverywhere) {
  const ClaimResult r = anisotropyClaim(lambdaInverseDampedEverywhere(), fewSamples());
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), std::set<std::string>{"singular_mass_slope"}) << r.evidence << "\n" << r.details;
}

CLAIM_MUTATION_TEST("anisotropy", AnisotropyFailsWhenTheOrthogonalMassKeepsTheSingularDirection) {
  const ClaimResult r = anisotropyClaim(orthogonalMassKeepsTheSingularDirection(), fewSamples());
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), std::set<std::string>{"orthogonal_mass_bounded"}) << r.evidence << "\n" << r.details;
}

// ---- the Panda's Lambda as the task's kinetic-energy metric -----------------------------------

TEST(PaperClaims, PandaLambdaHoldsWithTheLibrary) {
  const ClaimResult r = pandaLambdaClaim(PaperImplementation::product(), fewSamples());
  EXPECT_TRUE(r.pass) << r.evidence << "\n" << r.details;
  expectEveryCheckJudged(r);
}

CLAIM_MUTATION_TEST("panda_lambda", PandaLambdaFailsWhenJbarIsThePseudoInverse) {
  const ClaimResult r = pandaLambdaClaim(jbarIsPseudoInverse(), fewSamples());
  EXPECT_FALSE(r.pass);
  // J+ xdot has the right velocity but more energy than the minimum, and null-space motions lower it.
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"energy_metric", "minimum_energy"})) << r.evidence;
}

CLAIM_MUTATION_TEST("panda_lambda", PandaLambdaFailsWhenOneLinkMassIsOff5PercentInOneRoute) {
  const ClaimResult r = pandaLambdaClaim(linkMassOff5PercentInOneRoute(), fewSamples());
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"energy_metric", "minimum_energy"})) << r.evidence;
}

// ---- null-space leakage (§5.1, eqs. 24-26) --------------------------------------------------

TEST(PaperClaims, LeakageHoldsWithTheLibrary) {
  const ClaimResult r = leakageClaim(PaperImplementation::product(), fewSamples());
  EXPECT_TRUE(r.pass) << r.evidence;
  expectEveryCheckJudged(r);
  EXPECT_LT(r.check("jbar_no_leak")->worst_ratio, 0.1) << r.evidence;
}

// With `opspace paper --full`'s 200 random configurations per system: one random Gamma_0 on the
// Panda leaked only 7.6e-4 through J+ (and 8.3e-4 through DLS), which failed the per-sample
// form of pseudo_inverse_leaks and dls_leaks; their median form holds (in that run: J+ 0.22 on the
// Panda and 0.87 on the planar 3R on 3R, DLS 0.26 and 0.87).
TEST(PaperClaims, LeakageHoldsWithTheFullRunsSamples) {
  ClaimOptions o;
  o.samples = 200;
  const ClaimResult r = leakageClaim(PaperImplementation::product(), o);
  EXPECT_TRUE(r.pass) << r.evidence;
  EXPECT_LT(r.check("pseudo_inverse_leaks")->worst_ratio, 0.1) << r.evidence;
  EXPECT_LT(r.check("dls_leaks")->worst_ratio, 0.1) << r.evidence;
}

CLAIM_MUTATION_TEST("leakage", LeakageFailsWhenJbarIsThePseudoInverse) {
  const ClaimResult r = leakageClaim(jbarIsPseudoInverse(), fewSamples());
  // The route's N^T is then the kinematic projector: it leaks like the comparison.
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"jbar_no_leak"})) << r.evidence;
}

/// N where N^T belongs (the projector transposed): I - Jbar J instead of I - J^T Jbar^T.
PaperImplementation nullSpaceProjectorTransposed() {
  PaperImplementation impl = PaperImplementation::product();
  const auto product = impl.operational_space;
  impl.operational_space = [product](const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
    OperationalSpaceModel osm = product(model, q, qdot);
    if (osm.N_T) osm.N_T = Eigen::MatrixXd(osm.N_T->transpose());
    return osm;
  };
  return impl;
}

CLAIM_MUTATION_TEST("leakage", LeakageFailsWhenTheProjectorIsTransposed) {
  const ClaimResult r = leakageClaim(nullSpaceProjectorTransposed(), fewSamples());
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"jbar_no_leak"})) << r.evidence;
}

// ---- every claim can fail --------------------------------------------------------------------

// Every claim `opspace paper` reports has at least one mutation test (here or in
// test_paper_control_claims.cpp), and every registered mutation names a real claim.
TEST(PaperClaims, EveryRegisteredClaimHasAMutation) {
  std::set<std::string> ids;
  for (const auto& c : registeredClaims()) {
    ids.insert(c.id);
    EXPECT_FALSE(mutationRegistry()[c.id].empty()) << "claim '" << c.id << "' has no mutation test";
  }
  EXPECT_EQ(ids.size(), 16u);
  for (const auto& [claim, tests] : mutationRegistry())
    EXPECT_TRUE(ids.count(claim)) << "mutation tests registered for an unknown claim '" << claim << "'";
}

}  // namespace
}  // namespace opspace::studies::paper
