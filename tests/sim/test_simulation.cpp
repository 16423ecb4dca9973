// toolkit/sim: every integrator conserves the passive energy within a tolerance-derived bound,
// CVODE and Simbody's RKM agree on one trajectory, sampled controllers tick at exact times
// with zero-order hold, failures are reported with the time and the flag, and (platform note
// P2) SUNDIALS' CVODE and a Simbody integrator run in this one binary.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include <opspace/errors.hpp>
#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/control/controller.hpp>
#include <opspace/sim/integrator.hpp>
#include <opspace/sim/simulation.hpp>
#include "support/matrix_compare.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

RobotModel shippedModel(const std::string& name) { return RobotModel::fromUrdfFile(findShippedRobot(name).urdf_path); }

const std::vector<IntegratorKind> kAll = {IntegratorKind::CvodeAdams, IntegratorKind::CvodeBdf,
                                          IntegratorKind::ArkodeErk, IntegratorKind::Ida,
                                          IntegratorKind::SimbodyRkm};

struct EnergyTrace {
  std::vector<double> t, e;
};

EnergyTrace passiveRun(const RobotModel& model, IntegratorKind kind, double rtol, double duration) {
  RandomConfigurations rnd;
  const Eigen::VectorXd q0 = rnd.q(model), qd0 = rnd.qdot(model, 1.0);
  SimulationOptions options;
  options.duration = duration;
  options.output_period = 0.05;
  options.integrator.kind = kind;
  options.integrator.rtol = rtol;
  options.integrator.atol = rtol * 1e-2;
  Simulation sim(model, q0, qd0, options);
  EnergyTrace trace;
  sim.setRecorder([&](const Sample& s) {
    trace.t.push_back(s.t);
    trace.e.push_back(model.system().calcEnergy(s.state));
  });
  const SimulationResult r = sim.run();
  EXPECT_TRUE(r.completed) << r.message;
  return trace;
}

class PassiveEnergy : public ::testing::TestWithParam<IntegratorKind> {};

// Energy is not an invariant the integrators enforce, so its drift measures the global error:
// with local errors ~ rtol |y| per unit time, |E(t) - E(0)| <= C rtol t E_scale, where E_scale is
// the largest |E| along the motion. C = 20 covers the error-control slack of all five methods
// (measured on the seeded PUMA motion: worst drift / bound = 0.32 for cvode-bdf; each run prints
// its ratio).
TEST_P(PassiveEnergy, DriftIsBoundedByTheTolerance) {
  const RobotModel model = shippedModel("puma560");
  for (double rtol : {1e-6, 1e-9}) {
    const EnergyTrace tr = passiveRun(model, GetParam(), rtol, 1.0);
    ASSERT_GT(tr.e.size(), 10u);
    double worst = 0;
    for (size_t i = 0; i < tr.e.size(); ++i) worst = std::max(worst, std::abs(tr.e[i] - tr.e[0]));
    // Scale: the largest |E| seen (kinetic + potential, both O(J) here).
    double scale = 0;
    for (double e : tr.e) scale = std::max(scale, std::abs(e));
    const double bound = 20 * rtol * 1.0 * std::max(scale, 1.0);
    EXPECT_LE(worst, bound) << toString(GetParam()) << " rtol " << rtol;
    std::cout << "[ " << toString(GetParam()) << " rtol " << rtol << ": max |E - E0| = " << worst
              << " J, bound " << bound << " J, ratio " << worst / bound << " ]\n";
  }
}

INSTANTIATE_TEST_SUITE_P(AllIntegrators, PassiveEnergy, ::testing::ValuesIn(kAll),
                         [](const auto& p) {
                           std::string n = toString(p.param);
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(Integrators, CvodeAndSimbodyRkmAgreeOnOneTrajectory) {
  const RobotModel model = shippedModel("panda");
  RandomConfigurations rnd;
  const Eigen::VectorXd q0 = rnd.q(model), qd0 = rnd.qdot(model, 1.0);
  std::vector<Eigen::VectorXd> finals;
  for (IntegratorKind kind : {IntegratorKind::CvodeBdf, IntegratorKind::CvodeAdams, IntegratorKind::SimbodyRkm}) {
    SimulationOptions options;
    options.duration = 0.5;
    options.output_period = 0.0;
    options.integrator.kind = kind;
    options.integrator.rtol = 1e-10;
    options.integrator.atol = 1e-12;
    Simulation sim(model, q0, qd0, options);
    Eigen::VectorXd q_end;
    sim.setRecorder([&](const Sample& s) { q_end = model.q(s.state); });
    const SimulationResult r = sim.run();
    ASSERT_TRUE(r.completed) << r.message;
    EXPECT_DOUBLE_EQ(r.t_end, 0.5);
    finals.push_back(q_end);
  }
  // Each is within ~1e-8 of the truth at rtol 1e-10 over 0.5 s; allow 1e-6.
  EXPECT_TRUE(matricesNear(finals[0], finals[2], 0, 1e-6));
  EXPECT_TRUE(matricesNear(finals[1], finals[2], 0, 1e-6));
  // And the motion is not trivial (the comparison could not pass by standing still).
  EXPECT_GT((finals[0] - q0).norm(), 0.1);
}

// Records its tick times; the servo output is the tick time itself (to check the hold).
class TickRecorder final : public Controller {
 public:
  std::string name() const override { return "tick-recorder"; }
  void updateParameters(const ControllerContext& ctx) override {
    slow.push_back(ctx.t);
    order.push_back('s');
  }
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override {
    fast.push_back(ctx.t);
    order.push_back('f');
    tau = Eigen::VectorXd::Constant(ctx.model.nv(), ctx.t * 1e-3);  // small: a ramp of held values
  }
  std::vector<double> slow, fast;
  std::string order;
};

TEST(SampledController, TicksAtExactTimesWithZeroOrderHold) {
  const RobotModel model = shippedModel("planar_2r");
  SimulationOptions options;
  options.duration = 0.1;
  options.output_period = 0.00025;  // four samples per servo period
  options.integrator.kind = IntegratorKind::CvodeBdf;
  Simulation sim(model, Eigen::Vector2d(0.3, 0.5), Eigen::Vector2d::Zero(), options);
  auto ctrl = std::make_shared<TickRecorder>();
  ctrl->setRates(1e-3, 1e-2);
  sim.setController(ctrl);
  std::vector<std::pair<double, double>> held;  // (t, tau_0)
  sim.setRecorder([&](const Sample& s) { held.emplace_back(s.t, s.tau(0)); });
  const SimulationResult r = sim.run();
  ASSERT_TRUE(r.completed) << r.message;
  // Ticks at 0, 1 ms, ..., 99 ms (the tick at the end time is not taken: nothing follows it).
  ASSERT_EQ(ctrl->fast.size(), 100u);
  for (size_t k = 0; k < ctrl->fast.size(); ++k) EXPECT_NEAR(ctrl->fast[k], k * 1e-3, 1e-15) << k;
  ASSERT_EQ(ctrl->slow.size(), 10u);
  for (size_t k = 0; k < ctrl->slow.size(); ++k) EXPECT_NEAR(ctrl->slow[k], k * 1e-2, 1e-15) << k;
  // Where both tick, the slow layer runs first.
  EXPECT_EQ(ctrl->order.substr(0, 2), "sf");
  EXPECT_EQ(r.servo_ticks, 100);
  EXPECT_EQ(r.parameter_ticks, 10);
  // Zero-order hold: the torque recorded at t is the one computed at the last tick <= t.
  ASSERT_EQ(held.size(), 401u);
  for (const auto& [t, tau] : held) {
    const double last_tick = std::min(std::floor(t / 1e-3 + 1e-9) * 1e-3, 0.099);
    EXPECT_NEAR(tau, last_tick * 1e-3, 1e-15) << "t = " << t;
  }
}

// A controller that meets a singularity it cannot handle (opspace::Singular, e.g. an exact
// null-space inverse at rank deficiency) ends the run like a non-finite torque: not complete,
// the message names the controller, the layer and the time, and the trajectory up to there is
// kept. Without the conversion the exception would escape run() and lose everything.
class SingularAfter final : public Controller {
 public:
  std::string name() const override { return "singular-after"; }
  void updateParameters(const ControllerContext& ctx) override {
    if (ctx.t >= 0.05 - 1e-12) throw Singular("J W^-1 J^T is rank deficient");
  }
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override { tau = Eigen::VectorXd::Zero(ctx.model.nv()); }
};

TEST(SampledController, SingularControllerEndsTheRunAndKeepsThePartialTrajectory) {
  const RobotModel model = shippedModel("planar_2r");
  SimulationOptions options;
  options.duration = 0.2;
  options.output_period = 0.01;
  Simulation sim(model, Eigen::Vector2d(0.3, 0.5), Eigen::Vector2d::Zero(), options);
  auto ctrl = std::make_shared<SingularAfter>();
  ctrl->setRates(1e-3, 1e-2);
  sim.setController(ctrl);
  double last_t = -1;
  sim.setRecorder([&](const Sample& smp) { last_t = smp.t; });
  const SimulationResult r = sim.run();
  EXPECT_FALSE(r.completed);
  EXPECT_NE(r.message.find("controller 'singular-after' (parameter layer) at t = 0.05"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("rank deficient"), std::string::npos) << r.message;
  EXPECT_NEAR(last_t, 0.05, 1e-9);
  EXPECT_NEAR(r.t_end, 0.05, 1e-9);
}

TEST(Integrators, FailureNamesTheFlagAndTimeAndKeepsThePartialTrajectory) {
  const RobotModel model = shippedModel("puma560");
  SimulationOptions options;
  options.duration = 5.0;
  options.output_period = 0.01;
  options.integrator.kind = IntegratorKind::CvodeBdf;
  options.integrator.rtol = 1e-12;
  options.integrator.atol = 1e-14;
  options.integrator.max_steps = 20;  // far too few for 0.01 s at this tolerance
  Eigen::VectorXd qd(6);
  qd << 3, -2, 4, 5, -6, 7;
  Simulation sim(model, Eigen::VectorXd::Constant(6, 0.3), qd, options);
  long samples = 0;
  double last_t = -1;
  sim.setRecorder([&](const Sample& s) {
    ++samples;
    last_t = s.t;
  });
  const SimulationResult r = sim.run();
  EXPECT_FALSE(r.completed);
  EXPECT_NE(r.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("cvode-bdf failed at t = "), std::string::npos) << r.message;
  EXPECT_GE(samples, 2);
  EXPECT_LT(r.t_end, 5.0);
  EXPECT_DOUBLE_EQ(last_t, r.t_end);
}

TEST(Integrators, BadOptionsAreRejected) {
  const RobotModel model = shippedModel("planar_2r");
  IntegratorOptions bad;
  bad.rtol = 0;
  EXPECT_THROW(Integrator::create(model.system(), bad), std::invalid_argument);
  IntegratorOptions rkm;
  rkm.kind = IntegratorKind::SimbodyRkm;
  rkm.project = false;
  EXPECT_THROW(Integrator::create(model.system(), rkm), std::invalid_argument);
  EXPECT_THROW(parseIntegratorKind("euler"), std::invalid_argument);
  SimulationOptions options;
  options.duration = -1;
  EXPECT_THROW(Simulation(model, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), options), std::invalid_argument);
  auto c = std::make_shared<ZeroTorqueController>();
  EXPECT_THROW(c->setRates(0.0), std::invalid_argument);
}

// Platform note P2 through the toolkit: our CVODE (libopspace_integrators, SUNDIALS 6 hidden
// inside it) and Simbody's CPodes (libSimTKmath's bundled SUNDIALS) in one process, on one system.
TEST(PlatformP2, ToolkitCvodeAndSimbodyCpodesInOneBinary) {
  const RobotModel model = shippedModel("puma560");
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(6, 0.4), qd0 = Eigen::VectorXd::Constant(6, 0.5);
  SimulationOptions options;
  options.duration = 0.3;
  options.output_period = 0.0;
  options.integrator.kind = IntegratorKind::CvodeBdf;
  options.integrator.rtol = 1e-10;
  options.integrator.atol = 1e-12;
  Simulation sim(model, q0, qd0, options);
  Eigen::VectorXd q_cvode;
  sim.setRecorder([&](const Sample& s) { q_cvode = model.q(s.state); });
  ASSERT_TRUE(sim.run().completed);
  SimTK::CPodesIntegrator cpodes(model.system());
  cpodes.setAccuracy(1e-10);
  SimTK::TimeStepper ts(model.system(), cpodes);
  ts.initialize(sim.initialState());
  ts.stepTo(0.3);
  EXPECT_TRUE(matricesNear(model.q(cpodes.getState()), q_cvode, 0, 1e-6));
}

// The PUMA held by joint PD at a target, starting 0.1 rad off on every joint. Gains from the
// joint inertias at the target: omega = 20 rad/s, critically damped. (Equal gains on every
// joint would make the light wrist's sampled loop unstable at 1 kHz: kd T / A_ii must stay well
// below 2.)
struct PumaPd {
  Eigen::VectorXd qd, q0, kp, kd;
};
PumaPd pumaPd(const RobotModel& model) {
  PumaPd pd;
  pd.qd.resize(6);
  pd.qd << 0.3, -0.6, 0.9, 0.4, 0.7, -0.2;
  pd.q0 = pd.qd + Eigen::VectorXd::Constant(6, 0.1);
  SimTK::State at_target = model.defaultState();
  model.setState(at_target, pd.qd, Eigen::VectorXd::Zero(6));
  JointSpaceDynamics jsd;
  computeJointSpaceDynamics(model, at_target, jsd);
  const double w = 20.0;
  pd.kp = w * w * jsd.A.diagonal();
  pd.kd = 2 * w * jsd.A.diagonal();
  return pd;
}

TEST(JointPd, HoldsTheArmAtTheTargetWithGravityCompensation) {
  const RobotModel model = shippedModel("puma560");
  const PumaPd pd = pumaPd(model);
  const Eigen::VectorXd &qd = pd.qd, &q0 = pd.q0, &kp = pd.kp, &kd = pd.kd;
  for (IntegratorKind kind : kAll) {
    SimulationOptions options;
    options.duration = 1.5;
    options.output_period = 0.1;
    options.integrator.kind = kind;
    options.integrator.rtol = 1e-7;
    options.integrator.atol = 1e-9;
    Simulation sim(model, q0, Eigen::VectorXd::Zero(6), options);
    sim.setController(std::make_shared<JointPdController>(model, qd, kp, kd, true));
    Eigen::VectorXd q_end;
    sim.setRecorder([&](const Sample& s) { q_end = model.q(s.state); });
    const SimulationResult r = sim.run();
    ASSERT_TRUE(r.completed) << toString(kind) << ": " << r.message;
    std::cout << "[ joint-pd " << toString(kind) << ": " << r.stats.rhs_evaluations << " rhs, " << r.stats.steps
              << " steps, " << r.servo_ticks << " ticks, " << r.wall_seconds << " s wall ]\n";
    // Gravity is compensated exactly at q_d, so the PD loop converges to q_d (the 1 kHz hold
    // adds no steady-state error): after 1.5 s the error is far below the 0.1 rad start.
    EXPECT_LT((q_end - qd).cwiseAbs().maxCoeff(), 1e-3) << toString(kind);
  }
}

// At each 1 kHz tick the held torque changes and the integrator restarts (#21). ARKODE's
// explicit method has no history to lose, so its restart keeps the step size (ARKStepReset):
// a handful of RHS evaluations per tick, where a restart that estimates a new step size
// (ARKStepReInit, the named wrong restart) took 28 per tick on this run when put back. The
// trajectory is the one of a tight CVODE run.
TEST(Integrators, ArkodeKeepsItsStepSizeAcrossServoTicks) {
  const RobotModel model = shippedModel("puma560");
  const PumaPd pd = pumaPd(model);
  const Eigen::VectorXd &qd = pd.qd, &q0 = pd.q0, &kp = pd.kp, &kd = pd.kd;
  auto run = [&](IntegratorKind kind, double rtol, SimulationResult& result) {
    SimulationOptions options;
    options.duration = 0.3;
    options.output_period = 0.05;
    options.integrator.kind = kind;
    options.integrator.rtol = rtol;
    options.integrator.atol = rtol * 1e-2;
    Simulation sim(model, q0, Eigen::VectorXd::Zero(6), options);
    sim.setController(std::make_shared<JointPdController>(model, qd, kp, kd, true));
    std::vector<Eigen::VectorXd> qs;
    sim.setRecorder([&](const Sample& s) { qs.push_back(model.q(s.state)); });
    result = sim.run();
    EXPECT_TRUE(result.completed) << toString(kind) << ": " << result.message;
    return qs;
  };
  SimulationResult ark, ref;
  const auto q_ark = run(IntegratorKind::ArkodeErk, 1e-9, ark);
  const auto q_ref = run(IntegratorKind::CvodeAdams, 1e-12, ref);
  ASSERT_EQ(ark.servo_ticks, 300);
  const double per_tick = static_cast<double>(ark.stats.rhs_evaluations) / static_cast<double>(ark.servo_ticks);
  EXPECT_LT(per_tick, 12.0) << ark.stats.rhs_evaluations << " RHS evaluations in " << ark.servo_ticks << " ticks";
  EXPECT_EQ(ark.stats.reinitializations, 299);  // every tick but the first and the end restarts it
  // The step counter runs on through the restarts: at least one step per tick, counted once.
  EXPECT_GE(ark.stats.steps, ark.servo_ticks);
  EXPECT_LE(ark.stats.steps, 3 * ark.servo_ticks);
  ASSERT_EQ(q_ark.size(), q_ref.size());
  double worst = 0;
  for (size_t i = 0; i < q_ark.size(); ++i) worst = std::max(worst, (q_ark[i] - q_ref[i]).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 1e-7);
  EXPECT_GT((q_ark.back() - q_ark.front()).cwiseAbs().maxCoeff(), 1e-2);  // the arm moved
}

}  // namespace
}  // namespace opspace::test
