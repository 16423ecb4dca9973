// The control claims of the paper (tracking, singularity, dextrous, augmented, force, two_rate: studies/opspace/
// studies/paper/control_claims.cpp) hold with the product's controllers and FAIL with named
// wrong ones, built here from the public API and handed to the same claim functions through
// PaperImplementation::controller. Each test names the checks that must catch the mutation.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Simbody.h>
#include <functional>
#include <memory>
#include <set>
#include <string>

#include <opspace/compute.hpp>
#include <opspace/control/augmented_object_controller.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/studies/paper/claims.hpp>
#include "mutation_registry.hpp"

namespace opspace::studies::paper {
namespace {

/// A controller that runs another and then changes its torque (the mutation), forwarding the
/// name, the rates' layers and the diagnostics. `keep` holds whatever the inner one needs alive.
class Altered final : public Controller {
 public:
  using Change = std::function<void(const ControllerContext&, Eigen::VectorXd&)>;
  Altered(std::shared_ptr<Controller> inner, Change change, std::shared_ptr<void> keep = nullptr)
      : inner_(std::move(inner)), change_(std::move(change)), keep_(std::move(keep)) {}
  std::string name() const override { return inner_->name(); }
  void updateParameters(const ControllerContext& ctx) override { inner_->updateParameters(ctx); }
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override {
    inner_->servo(ctx, tau);
    if (change_) change_(ctx, tau);
  }
  void reset() override { inner_->reset(); }
  std::vector<std::string> diagnosticNames() const override { return inner_->diagnosticNames(); }
  Eigen::VectorXd diagnostics() const override { return inner_->diagnostics(); }

 private:
  std::shared_ptr<Controller> inner_;
  Change change_;
  std::shared_ptr<void> keep_;
};

SimTK::State stateOf(const RobotModel& model, const ControllerContext& ctx) {
  SimTK::State s = model.defaultState();
  model.setState(s, ctx.q, ctx.qdot);
  return s;
}

/// The implementation whose controller for the named run is `make(sim)`; other runs keep theirs.
PaperImplementation withController(const std::string& run, std::function<std::shared_ptr<Controller>(ScenarioSimulation&)> make) {
  PaperImplementation impl = PaperImplementation::product();
  impl.controller = [run, make](const std::string& name, ScenarioSimulation& sim) {
    return name == run ? make(sim) : sim.controller();
  };
  return impl;
}

/// The controller the same scenario builds with `overrides` (a product option used as the wrong
/// implementation, e.g. the naive inverse §5.3 compares against), kept alive with its assembly.
std::shared_ptr<Controller> controllerWith(const ScenarioSimulation& sim, const ScenarioOverrides& overrides) {
  Scenario sc = sim.scenario();
  applyOverrides(sc, overrides);
  auto other = std::make_shared<ScenarioSimulation>(sc);
  return std::make_shared<Altered>(other->controller(), nullptr, other);
}

// ---- tracking (§4, eq. 15) --------------------------------------------------------------------

TEST(PaperClaims, TrackingHoldsWithTheLibrary) {
  const ClaimResult r = trackingClaim(PaperImplementation::product(), ClaimOptions());
  EXPECT_TRUE(r.pass) << r.evidence;
  expectEveryCheckJudged(r);
}

/// The gravity compensation dropped: the servo's torque minus g(q).
CLAIM_MUTATION_TEST("tracking", TrackingFailsWhenTheGravityCompensationIsDropped) {
  const ClaimResult r = trackingClaim(withController("tracking", [](ScenarioSimulation& sim) {
                                        const RobotModel* model = &sim.model();
                                        return std::make_shared<Altered>(sim.controller(), [model](const ControllerContext& ctx, Eigen::VectorXd& tau) {
                                          tau -= computeGravityForces(*model, stateOf(*model, ctx));
                                        });
                                      }),
                                      ClaimOptions());
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"position_error"})) << r.evidence;
}

// ---- singularity (§5.3) -----------------------------------------------------------------------

TEST(PaperClaims, SingularityHoldsWithTheLibrary) {
  const ClaimResult r = singularityClaim(PaperImplementation::product(), ClaimOptions());
  EXPECT_TRUE(r.pass) << r.evidence;
  expectEveryCheckJudged(r);
}

/// The singular direction inverted exactly: the naive strategy's controller on the same line.
CLAIM_MUTATION_TEST("singularity", SingularityFailsWithTheNaiveInverse) {
  const ClaimResult r = singularityClaim(withController("singularity", [](ScenarioSimulation& sim) {
                                           ScenarioOverrides o;
                                           o.strategy = "naive";
                                           return controllerWith(sim, o);
                                         }),
                                         ClaimOptions());
  EXPECT_FALSE(r.pass) << r.evidence;
  // Past s = 0 the exact inverse of the vanishing direction blows up: the drives saturate (the
  // run completes only because they do) and the arm leaves the line.
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"torque_step", "perpendicular_error", "within_limits"})) << r.evidence;
}

// ---- dextrous coordination (§6.1, eqs. 30-32) -------------------------------------------------

TEST(PaperClaims, DextrousHoldsWithTheLibrary) {
  const ClaimResult r = dextrousClaim(PaperImplementation::product(), ClaimOptions());
  EXPECT_TRUE(r.pass) << r.evidence;
  expectEveryCheckJudged(r);
}

/// The coordination dropped in the coordinated run: its controller is the uncoordinated one.
CLAIM_MUTATION_TEST("dextrous", DextrousFailsWhenTheCoordinationIsDropped) {
  const ClaimResult r = dextrousClaim(withController("dextrous", [](ScenarioSimulation& sim) {
                                        ScenarioOverrides o;
                                        o.k_dextrous = 0.0;
                                        o.k_limit = 0.0;
                                        return controllerWith(sim, o);
                                      }),
                                      ClaimOptions());
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"mini_deviation_falls", "deviation_at_end", "within_limits"})) << r.evidence;
}

/// The posture servo applied in joint space, not through N^T: the coordinated controller's
/// torque plus A S^T (-2 k_d (q - q*) - kd_null qdot) on the mini's joints.
CLAIM_MUTATION_TEST("dextrous", DextrousFailsWhenThePostureTorqueIsNotProjected) {
  const ClaimResult r = dextrousClaim(
      withController("dextrous",
                     [](ScenarioSimulation& sim) {
                       const RobotModel* model = &sim.model();
                       const DextrousScenario d = *sim.scenario().dextrous;
                       return std::make_shared<Altered>(sim.controller(), [model, d](const ControllerContext& ctx, Eigen::VectorXd& tau) {
                         JointSpaceDynamics jd;
                         computeJointSpaceDynamics(*model, stateOf(*model, ctx), jd);
                         Eigen::VectorXd a = Eigen::VectorXd::Zero(ctx.q.size());
                         const Eigen::Index first_mini = ctx.q.size() - static_cast<Eigen::Index>(d.gains.target.size());
                         for (size_t k = 0; k < d.gains.target.size(); ++k) {
                           const Eigen::Index i = first_mini + static_cast<Eigen::Index>(k);
                           a(i) = -2.0 * d.gains.k_dextrous * (ctx.q(i) - d.gains.target[k]) - d.gains.kd_null * ctx.qdot(i);
                         }
                         tau += jd.A * a;
                       });
                     }),
      ClaimOptions());
  // The mini still reaches its posture: only the task sees the torque.
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"task_undisturbed"})) << r.evidence;
}

// ---- augmented object (§7, eq. 38) ------------------------------------------------------------

TEST(PaperClaims, AugmentedHoldsWithTheLibrary) {
  const ClaimResult r = augmentedClaim(PaperImplementation::product(), ClaimOptions());
  EXPECT_TRUE(r.pass) << r.evidence;
  expectEveryCheckJudged(r);
}

/// The controller's model of the object at half its mass (its estimate; the arms exact).
CLAIM_MUTATION_TEST("augmented", AugmentedFailsWhenTheObjectMassIsHalvedInTheController) {
  const ClaimResult r = augmentedClaim(withController("augmented", [](ScenarioSimulation& sim) {
                                         auto* aoc = dynamic_cast<AugmentedObjectController*>(sim.controller().get());
                                         EXPECT_NE(aoc, nullptr);
                                         if (aoc) aoc->setEstimate(std::shared_ptr<const RobotModel>(&sim.model(), [](const RobotModel*) {}), 0.5);
                                         return sim.controller();
                                       }),
                                       ClaimOptions());
  // 2e-2 against 1e-4 (the tension error lands near its bound too, so it is not asserted).
  EXPECT_TRUE(failedSet(r).count("tracking_error")) << r.evidence;
}

// ---- force control with and without decoupling (§4, eq. 16) -----------------------------------

TEST(PaperClaims, ForceHoldsWithTheLibrary) {
  const ClaimResult r = forceClaim(PaperImplementation::product(), ClaimOptions());
  EXPECT_TRUE(r.pass) << r.evidence;
  expectEveryCheckJudged(r);
}

/// The sweep's controller without dynamic decoupling (the comparison controller: constant
/// Lambda^, no mu^) in place of the decoupled one.
CLAIM_MUTATION_TEST("force", ForceFailsWithoutDecoupling) {
  const ClaimResult r = forceClaim(withController("force", [](ScenarioSimulation& sim) {
                                     ScenarioOverrides o;
                                     o.decoupling = "none";
                                     return controllerWith(sim, o);
                                   }),
                                   ClaimOptions());
  EXPECT_EQ(failedSet(r), (std::set<std::string>{"force_independent_of_motion", "motion_tracked"})) << r.evidence;
}

/// The centrifugal and Coriolis forces mu dropped from the decoupled controller (Lambda^ and p^
/// kept): its torque minus J^T mu(q, qdot) of the tool point.
CLAIM_MUTATION_TEST("force", ForceFailsWhenMuIsDropped) {
  const ClaimResult r = forceClaim(
      withController("force",
                     [](ScenarioSimulation& sim) {
                       OperationalPoint point;
                       point.link = sim.scenario().osc->tip;
                       point.p_L = sim.scenario().osc->point;
                       auto model = std::make_shared<Model>(Model::referencing(sim.model(), {point}));
                       auto data = std::make_shared<Data>(*model);
                       return std::make_shared<Altered>(
                           sim.controller(),
                           [model, data](const ControllerContext& ctx, Eigen::VectorXd& tau) {
                             compute(*model, *data, ctx.q, ctx.qdot);
                             const OperationalSpaceModel& osm = data->result(0);
                             tau -= osm.task.J.transpose() * *osm.mu;
                           },
                           std::make_shared<std::pair<std::shared_ptr<Model>, std::shared_ptr<Data>>>(model, data));
                     }),
      ClaimOptions());
  EXPECT_TRUE(failedSet(r).count("force_independent_of_motion")) << r.evidence;
}

// ---- the two-rate servo (§4, Fig. 4) ----------------------------------------------------------

TEST(PaperClaims, TwoRateHoldsWithTheLibrary) {
  const ClaimResult r = twoRateClaim(PaperImplementation::product(), ClaimOptions());
  EXPECT_TRUE(r.pass) << r.evidence;
  expectEveryCheckJudged(r);
}

/// A controller whose slow layer the simulation drives, changed by `late`: given each parameter
/// tick's context, it passes on another one (or none, to skip the update).
class SlowLayerAltered final : public Controller {
 public:
  /// Returns false to skip the update; may change q and qdot.
  using Change = std::function<bool(Eigen::VectorXd& q, Eigen::VectorXd& qdot)>;
  SlowLayerAltered(std::shared_ptr<Controller> inner, Change change) : inner_(std::move(inner)), change_(std::move(change)) {}
  std::string name() const override { return inner_->name(); }
  void updateParameters(const ControllerContext& ctx) override {
    ControllerContext altered{ctx.model, ctx.t, ctx.q, ctx.qdot, ctx.wrench};
    if (change_(altered.q, altered.qdot)) inner_->updateParameters(altered);
  }
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override { inner_->servo(ctx, tau); }
  void reset() override { inner_->reset(); }
  std::vector<std::string> diagnosticNames() const override { return inner_->diagnosticNames(); }
  Eigen::VectorXd diagnostics() const override { return inner_->diagnostics(); }

 private:
  std::shared_ptr<Controller> inner_;
  Change change_;
};

/// Every two-rate run's slow layer altered by a fresh `make()` (the single-rate run has no slow
/// layer the simulation drives).
PaperImplementation withSlowLayer(std::function<SlowLayerAltered::Change()> make) {
  PaperImplementation impl = PaperImplementation::product();
  impl.controller = [make](const std::string& name, ScenarioSimulation& sim) -> std::shared_ptr<Controller> {
    if (name.rfind("two_rate_", 0) != 0 || name == "two_rate_single") return sim.controller();
    return std::make_shared<SlowLayerAltered>(sim.controller(), make());
  };
  return impl;
}

/// The slow layer one parameter period late: each update uses the state of the previous one.
CLAIM_MUTATION_TEST("two_rate", TwoRateFailsWhenTheSlowLayerIsOnePeriodLate) {
  const ClaimResult r = twoRateClaim(withSlowLayer([] {
                                       auto previous = std::make_shared<std::pair<Eigen::VectorXd, Eigen::VectorXd>>();
                                       return [previous](Eigen::VectorXd& q, Eigen::VectorXd& qdot) {
                                         if (previous->first.size() == 0) *previous = {q, qdot};
                                         std::swap(previous->first, q);
                                         std::swap(previous->second, qdot);
                                         return true;
                                       };
                                     }),
                                     ClaimOptions());
  // At 1 kHz the late update is 1 ms stale: 5e4 times the tolerance. The staleness doubles at
  // every rate, so the fitted slope lands near its bound (1.27 against 1.25): not asserted.
  EXPECT_TRUE(failedSet(r).count("equal_rates_are_single_rate")) << r.evidence;
  EXPECT_FALSE(failedSet(r).count("runs_completed")) << r.evidence;
}

/// No slow layer at all: the parameters of the first tick held for the whole run.
CLAIM_MUTATION_TEST("two_rate", TwoRateFailsWhenTheParametersAreNeverUpdated) {
  const ClaimResult r =
      twoRateClaim(withSlowLayer([] { return [](Eigen::VectorXd&, Eigen::VectorXd&) { return false; }; }), ClaimOptions());
  EXPECT_TRUE(failedSet(r).count("equal_rates_are_single_rate")) << r.evidence;
  EXPECT_TRUE(failedSet(r).count("staleness_first_order")) << r.evidence;
}

}  // namespace
}  // namespace opspace::studies::paper
