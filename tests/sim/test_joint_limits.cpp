// Honest simulation (issue #19): the URDF's position limits as compliant stops
// (ModelOptions::joint_stops) and its effort limits as torque saturation
// (SimulationOptions::effort_limits), with what the run did beyond them in
// SimulationResult::limits. Routes: the stop's static balance in closed form (a constant
// torque held against the stop penetrates tau / k, k = frequency^2 A_jj(q = 0)); the clamped
// run against a run whose controller commands the clamped torque itself; the stops invisible
// to the operational-space model (A, b, g with and without them).

#include <Simbody.h>
#include <gtest/gtest.h>

#include <cmath>

#include <opspace/control/controller.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/model/robot_model.hpp>
#include <opspace/sim/simulation.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"

namespace opspace::test {
namespace {

/// A constant torque, with a little joint damping so that the arm comes to rest.
class Push final : public Controller {
 public:
  explicit Push(Eigen::VectorXd tau, double damping = 0.0) : tau_(std::move(tau)), damping_(damping) {}
  std::string name() const override { return "push"; }
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override { tau = tau_ - damping_ * ctx.qdot; }

 private:
  Eigen::VectorXd tau_;
  double damping_;
};

RobotModel planar2r(bool stops) {
  ModelOptions o;
  o.joint_stops.enabled = stops;
  return RobotModel::fromUrdfFile(findShippedRobot("planar_2r").urdf_path, o);
}

SimulationOptions runFor(double duration) {
  SimulationOptions so;
  so.duration = duration;
  so.output_period = 0.01;
  so.integrator.kind = IntegratorKind::CvodeBdf;
  so.integrator.rtol = 1e-10;
  so.integrator.atol = 1e-12;
  return so;
}

// The planar 2R's joint 2 (limits +-pi) pushed with 5 N m into its upper stop: at rest it sits
// tau / k past the limit, k = 1000^2 A_22(q = 0); without stops it goes on turning.
TEST(JointStops, AConstantTorqueRestsAgainstTheStopAtTauOverK) {
  const RobotModel with = planar2r(true), without = planar2r(false);
  const double hi = with.upperLimits()(1);
  ASSERT_TRUE(std::isfinite(hi));
  Eigen::VectorXd q0(2), tau(2);
  q0 << 0.0, hi - 0.05;
  tau << 0.0, 5.0;
  JointSpaceDynamics d0;
  computeJointSpaceDynamics(with, stateAt(with, Eigen::VectorXd::Zero(2)), d0);
  const double k = 1e6 * d0.A(1, 1);
  for (const RobotModel* m : {&with, &without}) {
    Simulation sim(*m, q0, Eigen::VectorXd::Zero(2), runFor(3.0));
    auto push = std::make_shared<Push>(tau, 0.0);
    push->setRates(1e-3);
    sim.setController(push);
    Eigen::VectorXd q_end;
    sim.setRecorder([&](const Sample& s) { q_end = m->q(s.state); });
    const SimulationResult r = sim.run();
    ASSERT_TRUE(r.completed) << r.message;
    if (m == &with) {
      // Joint 1 is free: the reaction turns the whole arm, but joint 2 rests on its stop
      // (the Hunt-Crossley damping removes the bounce).
      EXPECT_NEAR(q_end(1) - hi, tau(1) / k, 0.02 * tau(1) / k) << "penetration " << q_end(1) - hi << " against tau/k " << tau(1) / k;
      EXPECT_GT(r.limits.past_limit_ticks, 0);
      // The impact goes deeper than the rest: about v / frequency for an arrival at v < 5 rad/s.
      EXPECT_GE(r.limits.peak_past_limit, 0.98 * tau(1) / k);
      EXPECT_LT(r.limits.peak_past_limit, 5e-3);
      ASSERT_FALSE(r.limits.events.empty());
      EXPECT_EQ(r.limits.events.front().kind, "limit");
      EXPECT_EQ(r.limits.events.front().joint, "joint2");
    } else {
      EXPECT_GT(q_end(1) - hi, 1.0) << "without stops the joint turns on";
    }
  }
}

// The stops are a force element of the simulated system: the operational-space model's A, b, g
// do not change, even past a limit.
TEST(JointStops, TheModelDoesNotSeeThem) {
  const RobotModel with = planar2r(true), without = planar2r(false);
  Eigen::VectorXd q(2), qd(2);
  q << 0.3, with.upperLimits()(1) + 0.01;
  qd << 0.4, -0.7;
  JointSpaceDynamics a, b;
  computeJointSpaceDynamics(with, stateAt(with, q, qd), a);
  computeJointSpaceDynamics(without, stateAt(without, q, qd), b);
  EXPECT_TRUE(matricesNear(a.A, b.A, 0, 0));
  EXPECT_TRUE(matricesNear(a.b, b.b, 0, 0));
  EXPECT_TRUE(matricesNear(a.g, b.g, 0, 0));
  // ... while the forward dynamics do: the stop pushes joint 2 back.
  SimTK::State sw = stateAt(with, q, qd), so = stateAt(without, q, qd);
  with.setJointForces(sw, Eigen::VectorXd::Zero(2));
  without.setJointForces(so, Eigen::VectorXd::Zero(2));
  with.system().realize(sw, SimTK::Stage::Acceleration);
  without.system().realize(so, SimTK::Stage::Acceleration);
  EXPECT_LT(with.qddot(sw)(1), without.qddot(so)(1) - 1.0);
}

// Commanding twice the effort limit with saturation on is the same run as commanding the
// limit itself; the report counts every tick and one interval per joint.
TEST(EffortLimits, AClampedRunIsTheRunOfTheClampedCommand) {
  const RobotModel model = planar2r(false);
  const double e1 = model.joints()[0].effort, e2 = model.joints()[1].effort;
  ASSERT_TRUE(std::isfinite(e1) && std::isfinite(e2));
  Eigen::VectorXd q0(2), over(2), at_limit(2);
  q0 << 0.2, 0.5;
  over << 2.0 * e1, -3.0 * e2;
  at_limit << e1, -e2;
  SimulationOptions so = runFor(0.2);
  so.effort_limits = true;
  auto run = [&](const Eigen::VectorXd& tau, bool clamp, SimulationResult& r) {
    SimulationOptions o = so;
    o.effort_limits = clamp;
    Simulation sim(model, q0, Eigen::VectorXd::Zero(2), o);
    auto push = std::make_shared<Push>(tau, 0.0);
    push->setRates(1e-3);
    sim.setController(push);
    Eigen::VectorXd q_end, tau_seen;
    sim.setRecorder([&](const Sample& s) {
      q_end = model.q(s.state);
      tau_seen = s.tau;
    });
    r = sim.run();
    EXPECT_TRUE(r.completed) << r.message;
    return std::pair{q_end, tau_seen};
  };
  SimulationResult clamped, reference, unclamped;
  const auto [q_c, tau_c] = run(over, true, clamped);
  const auto [q_r, tau_r] = run(at_limit, true, reference);
  const auto [q_u, tau_u] = run(over, false, unclamped);
  EXPECT_TRUE(matricesNear(q_c, q_r, 0, 1e-12)) << q_c.transpose() << " vs " << q_r.transpose();
  EXPECT_TRUE(matricesNear(tau_c, at_limit, 0, 0)) << "the recorder sees the applied torque";
  EXPECT_GT((q_u - q_c).norm(), 0.1) << "without saturation the arm goes further";
  EXPECT_EQ(clamped.limits.saturated_ticks, clamped.servo_ticks);
  EXPECT_DOUBLE_EQ(clamped.limits.peak_effort_ratio, 3.0);
  long effort_events = 0;
  for (const auto& e : clamped.limits.events) effort_events += e.kind == "effort";
  EXPECT_EQ(effort_events, 2) << "one interval per joint, the whole run";
  EXPECT_EQ(reference.limits.saturated_ticks, 0) << "exactly at the limit is not beyond it";
  EXPECT_EQ(unclamped.limits.saturated_ticks, unclamped.servo_ticks) << "reported even when not clamped";
}

}  // namespace
}  // namespace opspace::test
