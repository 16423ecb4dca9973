// Control through kinematic singularities (paper section 5.3; toolkit/control/singularity_control),
// in closed loop on the real dynamics:
//   the PUMA along a straight line whose midpoint is exactly wrist-singular;
//   the PUMA stretched to its elbow boundary and back, crossing or not according to the sign of
//   the commanded rate of s, from either side;
//   the 7-DOF Panda's wrist point through its elbow singularity;
// with the same runs under the naive inverse as the route that shows what the assertions catch.
#include <Simbody.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <optional>

#include <opspace/control/singularity_control.hpp>
#include <opspace/dynamics/inverse_kinematics.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/systems/shipped_singularities.hpp>
#include <opspace/sim/simulation.hpp>
#include "support/model_state.hpp"

namespace opspace::test {
namespace {

struct CrossingRun {
  bool completed = false;
  std::string message;
  double peak_tau = 0, peak_step = 0, transition_step = 0, peak_perp = 0, final_s = 0, min_abs_s = 1e9;
  double final_pose_error = 0;
  std::vector<std::pair<double, double>> s_samples;  // (t, s) at every servo tick, from the recorded q
  bool finite = true;
  std::vector<NeighbourhoodEvent> events;
  Eigen::VectorXd q_end;
};

// The line from the pose of qa to the pose of qb (or, with through_qa, the line whose midpoint is
// the pose of qa: it starts at the reflection of qb's pose through qa's, solved by IK).
// The factors: the closed forms found by structure and the numeric sigma_min (findSingularities);
// s(q(t)) is recorded from the states, followed along the run as the controller follows it.
CrossingRun crossing(const RobotModel& model, const OperationalPoint& point, const Eigen::VectorXd& qa_in,
             const Eigen::VectorXd& qb, bool back, SingularityControlOptions opt, double T_move, double duration, bool through_qa = false) {
  TaskKinematics ka, kb;
  Eigen::VectorXd qa = qa_in;
  computeTaskKinematics(model, stateAt(model, qa), point, ka);
  computeTaskKinematics(model, stateAt(model, qb), point, kb);
  if (through_qa) {
    const Eigen::Vector3d p0 = 2 * ka.p_BP - kb.p_BP;
    const Eigen::Matrix3d R0 = ka.R_BL * kb.R_BL.transpose() * ka.R_BL;
    qa = solveInverseKinematics(model, point, p0, R0, 2 * qa - qb).q;
    computeTaskKinematics(model, stateAt(model, qa), point, ka);
  }
  opt.singularities = findSingularities(model, point);
  auto ctrl = std::make_shared<SingularityController>(point, lineTrajectory(ka.p_BP, ka.R_BL, kb.p_BP, kb.R_BL, 0.2, T_move, back, 0.3), opt);
  SimulationOptions so;
  so.duration = duration;
  so.output_period = 0.001;
  so.integrator.kind = IntegratorKind::CvodeBdf;
  so.integrator.rtol = 1e-8;
  so.integrator.atol = 1e-10;
  Simulation sim(model, qa, Eigen::VectorXd::Zero(model.nv()), so);
  sim.setController(ctrl);
  CrossingRun r;
  const Eigen::Vector3d p_end = back ? ka.p_BP : kb.p_BP;  // where the line ends
  std::optional<SingularityFactors> followed;
  sim.setRecorder([&](const Sample& smp) {
    r.finite = r.finite && smp.tau.allFinite() && model.q(smp.state).allFinite();
    const Eigen::VectorXd q = model.q(smp.state);
    followed = followed ? opt.singularities->follow(q, opt.eta, *followed) : opt.singularities->evaluate(q, opt.eta);
    SingularityFactor f;
    f.value = std::numeric_limits<double>::quiet_NaN();  // a missing factor fails every check below
    for (const auto& x : followed->factors)
      if (x.name == opt.factor) f = x;
    r.finite = r.finite && std::isfinite(f.value);
    r.min_abs_s = std::min(r.min_abs_s, std::abs(f.value));
    r.final_s = f.value;
    r.q_end = model.q(smp.state);
    r.s_samples.emplace_back(smp.t, f.value);
    TaskKinematics k;
    computeTaskKinematics(model, smp.state, point, k);
    r.final_pose_error = (k.p_BP - p_end).norm();
  });
  const auto res = sim.run();
  r.completed = res.completed;
  r.message = res.message;
  r.peak_tau = ctrl->peakTorque();
  r.peak_step = ctrl->peakTorqueStep();
  r.transition_step = ctrl->peakTransitionStep();
  r.peak_perp = ctrl->peakPerpendicularError();
  r.events = ctrl->events();
  return r;
}

CrossingRun crossing(const std::string& robot_name, const OperationalPoint& point, const Eigen::VectorXd& qa,
             const Eigen::VectorXd& qb, bool back, SingularityControlOptions opt, double T_move, double duration, bool through_qa = false) {
  return crossing(RobotModel::fromUrdfFile(findShippedRobot(robot_name).urdf_path), point, qa, qb, back, std::move(opt), T_move,
                  duration, through_qa);
}

const double kElbowPuma = std::atan2(-0.4331, 0.0203) + M_PI;  // d4 c3 + a3 s3 = 0
const double kElbowPanda = std::atan2(-0.0825 * 0.7, 0.316 * 0.384 - 0.0825 * 0.0825);

CrossingRun wristLine(SingularityStrategy strategy) {
  const auto robot = findShippedRobot("puma560");
  Eigen::VectorXd mid = robot.nominal_q, end = robot.nominal_q;
  mid(4) = 0.0;  // exactly wrist-singular
  end(4) = -0.35;
  end(0) += 0.2;
  SingularityControlOptions opt;
  opt.strategy = strategy;
  opt.factor = "wrist";
  return crossing("puma560", pointOn("link6", Eigen::Vector3d(0, 0, 0.1)), mid, end, false, opt, 1.5, 2.5, true);
}

CrossingRun elbowStretch(double side, int rate_sign, double band = 0.5,
                         SingularityCommand command = SingularityCommand::Cross) {
  const auto robot = findShippedRobot("puma560");
  Eigen::VectorXd qa = robot.nominal_q, qb = robot.nominal_q;
  qa(2) = kElbowPuma + side * 0.5;
  qb(2) = kElbowPuma;
  SingularityControlOptions opt;
  opt.factor = "elbow";
  opt.rate_sign = rate_sign;
  opt.band = band;
  opt.command = command;
  return crossing("puma560", pointOn("link6", Eigen::Vector3d(0, 0, 0.1)), qa, qb, true, opt, 1.5, 3.7);
}

// Stated bound of docs/singularities.md: with the blend, no servo tick (1 ms) changes any joint
// torque by more than 1 N m on these runs, transitions included.
constexpr double kTorqueStepBound = 1.0;

TEST(SingularityControl, PumaCrossesTheWristSingularityWithBoundedTorquesAndNoNaN) {
  const CrossingRun r = wristLine(SingularityStrategy::Consistent);
  ASSERT_TRUE(r.completed) << r.message;
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.min_abs_s, 1e-3);                                      // it does pass through q5 = 0
  EXPECT_LT(r.final_s, -0.3);                                        // and ends on the other side
  EXPECT_LT(r.peak_perp, 1e-3);                                      // orthogonal task tracked
  EXPECT_LT(r.peak_tau, 60.0);
  EXPECT_LE(r.peak_step, kTorqueStepBound);
  EXPECT_LE(r.transition_step, kTorqueStepBound);
  EXPECT_GT(r.transition_step, 0.0);                                 // the blend was exercised
  // Entry and exit, each at the first tick beyond the boundary, in the recorded s(q(t)).
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_TRUE(r.events[0].entered);
  EXPECT_FALSE(r.events[1].entered);
  for (const auto& e : r.events) {
    size_t k = 0;
    while (k < r.s_samples.size() && std::abs(r.s_samples[k].first - e.t) > 1e-9) ++k;
    ASSERT_LT(k, r.s_samples.size()) << "no sample at the event time " << e.t;
    ASSERT_GT(k, 0u);
    const double now = std::abs(r.s_samples[k].second), before = std::abs(r.s_samples[k - 1].second);
    if (e.entered) {
      EXPECT_LE(now, 0.05);
      EXPECT_GT(before, 0.05);
    } else {
      EXPECT_GT(now, 0.05);
      EXPECT_LE(before, 0.05);
    }
    EXPECT_NEAR(e.s, r.s_samples[k].second, 1e-12);
  }
  // The naive inverse on the same line: a torque step far above the bound.
  const CrossingRun naive = wristLine(SingularityStrategy::Naive);
  EXPECT_GT(naive.peak_step, 10.0 * kTorqueStepBound);
}

TEST(SingularityControl, ElbowPostureAfterTheBoundaryFollowsTheRateSignFromEitherSide) {
  for (double side : {-1.0, 1.0}) {  // q3 below (s > 0) or above (s < 0) the stretched elbow
    const double s_start = side < 0 ? 1.0 : -1.0;
    const CrossingRun keep_rate = elbowStretch(side, 0);             // the entry rate's sign: cross
    const CrossingRun bounce = elbowStretch(side, static_cast<int>(s_start));  // back to the entry side
    for (const CrossingRun* r : {&keep_rate, &bounce}) {
      ASSERT_TRUE(r->completed) << r->message;
      EXPECT_TRUE(r->finite);
      EXPECT_LT(r->peak_perp, 1e-3);
      EXPECT_LT(r->final_pose_error, 1e-3);  // back at the start pose either way
      EXPECT_LE(r->peak_step, kTorqueStepBound);
    }
    EXPECT_LT(keep_rate.final_s * s_start, -0.05) << "side " << side;  // crossed: the other elbow posture
    EXPECT_NEAR(keep_rate.q_end(2), kElbowPuma - side * 0.5, 0.05);
    EXPECT_GT(bounce.final_s * s_start, 0.05) << "side " << side;      // same posture as at the start
    EXPECT_NEAR(bounce.q_end(2), kElbowPuma + side * 0.5, 0.05);
  }
}

TEST(SingularityControl, ApproachHoldsTheSingularityAndStayOutKeepsAway) {
  // approach: s -> 0 inside D and held there, while the line returns (the radial direction is
  // given up); stay-out: s is driven back beyond eta on the entry side.
  const CrossingRun in = elbowStretch(-1.0, 0, 0.5, SingularityCommand::Approach);
  ASSERT_TRUE(in.completed) << in.message;
  EXPECT_TRUE(in.finite);
  EXPECT_LT(std::abs(in.final_s), 1e-3);
  EXPECT_LT(in.peak_perp, 1e-3);
  EXPECT_LE(in.peak_step, kTorqueStepBound);
  const CrossingRun out = elbowStretch(-1.0, 0, 0.5, SingularityCommand::StayOut);
  ASSERT_TRUE(out.completed) << out.message;
  EXPECT_TRUE(out.finite);
  EXPECT_GT(out.min_abs_s, 0.03);  // never deeper than 60 % of eta = 0.05
  EXPECT_GT(out.final_s, 0.05);    // the entry side
  EXPECT_LT(out.final_pose_error, 1e-3);
  EXPECT_LE(out.peak_step, kTorqueStepBound);
}

TEST(SingularityControl, BlendBandKeepsTheTransitionTorqueStepSmall) {
  const CrossingRun blended = elbowStretch(-1.0, 0, 0.5);
  const CrossingRun hard = elbowStretch(-1.0, 0, 0.0);  // switch at |s| = eta with no band
  ASSERT_TRUE(blended.completed);
  EXPECT_LE(blended.transition_step, kTorqueStepBound);
  EXPECT_GT(hard.transition_step, 2.0 * blended.transition_step)
      << "hard " << hard.transition_step << " blended " << blended.transition_step;
}

TEST(SingularityControl, PandaWristPointCrossesTheElbowSingularity) {
  const auto robot = findShippedRobot("panda");
  Eigen::VectorXd qa = robot.nominal_q, qb = robot.nominal_q;
  qa(3) = kElbowPanda - 0.3;
  qb(3) = kElbowPanda;
  SingularityControlOptions opt;
  opt.factor = "elbow";
  opt.eta = 0.01;
  opt.kp_posture = 25;
  opt.kd_posture = 10;
  const OperationalPoint wrist = pointOn("panda_link5", Eigen::Vector3d::Zero(), TaskSelection::position());
  const CrossingRun r = crossing("panda", wrist, qa, qb, true, opt, 1.5, 3.7);
  ASSERT_TRUE(r.completed) << r.message;
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.min_abs_s, 1e-3);
  EXPECT_LT(r.final_s, -0.01);  // crossed: q4 on the other side of -0.467
  EXPECT_NEAR(r.q_end(3), kElbowPanda + 0.3, 0.05);
  EXPECT_LT(r.q_end(3), -0.0698);  // still inside the Panda's joint range
  EXPECT_LT(r.peak_perp, 1e-3);
  EXPECT_LT(r.final_pose_error, 1e-3);
  EXPECT_LE(r.peak_step, kTorqueStepBound);
  opt.strategy = SingularityStrategy::Naive;
  const CrossingRun naive = crossing("panda", wrist, qa, qb, true, opt, 1.5, 3.7);
  EXPECT_TRUE(!naive.completed || naive.peak_tau > 1e3) << naive.peak_tau;
}

// Robots without a closed form (#20): the numeric factor sigma_min drives the same controller.
// A UR-style 6-DOF arm (tests/data/ur_style_6dof.urdf: three parallel axes, an offset wrist)
// along a straight line whose midpoint is exactly wrist-singular (wrist_2 = 0), and the shipped
// PUMA's wrist line with sigma_min in place of its analytic wrist factor.
TEST(SingularityControl, NumericFactorCrossesTheWristSingularityOfAnArmWithoutAClosedForm) {
  const RobotModel ur = RobotModel::fromUrdfFile(std::string(OPSPACE_TEST_DATA) + "/ur_style_6dof.urdf");
  ASSERT_EQ(findAnalyticSingularities(ur), nullptr);
  Eigen::VectorXd mid(6), end(6);
  mid << 0.3, -1.2, 1.4, -1.7, 0.0, 0.3;
  end << 0.5, -1.2, 1.4, -1.7, -0.35, 0.3;
  SingularityControlOptions opt;
  opt.factor = "sigma_min";
  opt.eta = 0.02;
  const OperationalPoint tool = pointOn("tool0", Eigen::Vector3d(0, 0, 0.05));
  const CrossingRun r = crossing(ur, tool, mid, end, false, opt, 1.5, 2.5, true);
  ASSERT_TRUE(r.completed) << r.message;
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.min_abs_s, 1e-3);  // through the singular pose
  EXPECT_LT(r.s_samples.front().second, -0.05);  // det J < 0 at the start, > 0 at the end: crossed
  EXPECT_GT(r.final_s, 0.05);
  EXPECT_NEAR(r.q_end(4), -0.35, 0.02);
  EXPECT_LT(r.peak_perp, 1e-3);
  EXPECT_LT(r.final_pose_error, 1e-3);
  EXPECT_LE(r.peak_step, kTorqueStepBound);
  EXPECT_LE(r.transition_step, kTorqueStepBound);
  EXPECT_GT(r.transition_step, 0.0);
  ASSERT_EQ(r.events.size(), 2u);
  opt.strategy = SingularityStrategy::Naive;
  const CrossingRun naive = crossing(ur, tool, mid, end, false, opt, 1.5, 2.5, true);
  EXPECT_TRUE(!naive.completed || naive.peak_step > 10.0 * kTorqueStepBound) << naive.peak_step;
}

// The Panda's 6-D flange task (redundant by one; no closed form): out to the stretched-elbow
// singular pose and back. Its singular set has codimension two (q4 = q4* and q5 = 0), where
// sigma_min is a cone: the controller latches the singular pair at the entry into D, and the
// arm crosses to the other elbow posture with the torque-step bound of the shipped scenarios.
TEST(SingularityControl, PandaFlangeTaskCrossesItsElbowSingularityWithTheNumericFactor) {
  const auto robot = findShippedRobot("panda");
  Eigen::VectorXd qa = robot.nominal_q, qb = robot.nominal_q;
  qa(3) = kElbowPanda - 0.3;
  qb(3) = kElbowPanda;
  SingularityControlOptions opt;
  opt.factor = "sigma_min";
  opt.eta = 0.01;
  opt.kp_posture = 25;
  opt.kd_posture = 10;
  const OperationalPoint flange = pointOn("panda_link8");
  const CrossingRun r = crossing("panda", flange, qa, qb, true, opt, 1.5, 3.7);
  ASSERT_TRUE(r.completed) << r.message;
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.min_abs_s, 1e-3);
  EXPECT_GT(r.s_samples.front().second, 0.03);
  EXPECT_LT(r.final_s, -0.03);  // crossed: the followed sign changed
  EXPECT_NEAR(r.q_end(3), kElbowPanda + 0.3, 0.05);
  EXPECT_LT(r.q_end(3), -0.0698);  // inside the joint range
  EXPECT_LT(r.peak_perp, 1e-3);
  EXPECT_LT(r.final_pose_error, 1e-3);
  EXPECT_LE(r.peak_step, kTorqueStepBound);
  // The named wrong implementation: the followed sigma_min as the level-2 coordinate throughout
  // (no latched pair). At the cone's apex its gradient turns within a tick.
  SingularityControlOptions cone = opt;
  cone.latch_pair = false;
  const CrossingRun unlatched = crossing("panda", flange, qa, qb, true, cone, 1.5, 3.7);
  EXPECT_TRUE(!unlatched.completed || unlatched.peak_step > 10.0 * kTorqueStepBound) << unlatched.peak_step;
  opt.strategy = SingularityStrategy::Naive;
  const CrossingRun naive = crossing("panda", flange, qa, qb, true, opt, 1.5, 3.7);
  EXPECT_TRUE(!naive.completed || naive.peak_step > 10.0 * kTorqueStepBound) << naive.peak_step;
}

TEST(SingularityControl, RejectsBadOptionsAndMismatchedTasks) {
  const TaskTrajectory hold = holdTrajectory(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  SingularityControlOptions opt;
  opt.singularities = shippedAnalyticSingularities("puma560");
  opt.factor = "wrist";
  EXPECT_NO_THROW(SingularityController(pointOn("link6"), hold, opt));
  auto expectThrow = [&](SingularityControlOptions o, const OperationalPoint& p, const std::string& what) {
    try {
      SingularityController c(p, hold, o);
      ADD_FAILURE() << "no throw for " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  SingularityControlOptions o = opt;
  o.factor = "knee";
  expectThrow(o, pointOn("link6"), "no singularity factor 'knee' (it has elbow, shoulder, wrist)");
  o = opt;
  o.singularities = shippedAnalyticSingularities("panda");
  o.factor = "elbow";
  expectThrow(o, pointOn("panda_link8"), "do not describe this operational point's task");
  o = opt;
  o.singularities = nullptr;
  expectThrow(o, pointOn("link6"), "no singularity factors given");
  o = opt;
  o.eta = -1;
  expectThrow(o, pointOn("link6"), "eta must be finite and > 0");
  o = opt;
  o.rate_sign = 3;
  expectThrow(o, pointOn("link6"), "rate_sign");
  o = opt;
  o.band = std::numeric_limits<double>::quiet_NaN();
  expectThrow(o, pointOn("link6"), "band must be finite");
  EXPECT_THROW(parseSingularityStrategy("magic"), std::invalid_argument);
  EXPECT_EQ(parseSingularityStrategy("dls"), SingularityStrategy::DampedLeastSquares);
  EXPECT_EQ(parseSingularityCommand("stay-out"), SingularityCommand::StayOut);
}

TEST(SingularityControl, BlendWeightIsC1AndOneInside) {
  SingularityControlOptions opt;
  opt.singularities = shippedAnalyticSingularities("puma560");
  opt.factor = "wrist";
  opt.eta = 0.1;
  opt.band = 0.5;
  const SingularityController c(pointOn("link6"), holdTrajectory(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()), opt);
  EXPECT_EQ(c.blendWeight(0.0), 1.0);
  EXPECT_EQ(c.blendWeight(0.1), 1.0);
  EXPECT_EQ(c.blendWeight(0.16), 0.0);
  EXPECT_NEAR(c.blendWeight(0.15), 0.0, 1e-20);
  EXPECT_NEAR(c.blendWeight(0.125), 0.5, 1e-12);
  const double h = 1e-7;  // slope zero at both ends (C1)
  // Slope at the middle -1.5 / (eta band) = -30; at both ends it vanishes (C1).
  EXPECT_NEAR((c.blendWeight(0.125 + h) - c.blendWeight(0.125 - h)) / (2 * h), -30.0, 1e-5);
  EXPECT_NEAR((c.blendWeight(0.1 + h) - c.blendWeight(0.1)) / h, 0.0, 1e-3);
  EXPECT_NEAR((c.blendWeight(0.15) - c.blendWeight(0.15 - h)) / h, 0.0, 1e-3);
}

}  // namespace
}  // namespace opspace::test
