// The operational-space controller in closed loop (toolkit/sim): with perfect estimates the
// task error obeys the unit-mass dynamics of eq. 15 (e'' + kv e' + kp e = 0), up to the
// effect of the sampling, which shrinks in proportion to the servo period; and a posture task
// projected with Jbar leaves the end-effector task alone, while J+ and DLS disturb it.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <iostream>

#include <opspace/control/operational_space_controller.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/sim/simulation.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"

namespace opspace::test {
namespace {

opspace::ShippedRobot shipped(const std::string& name) { return findShippedRobot(name); }

// Worst deviation of the measured position error from the ideal critically damped response
// e(t) = e0 (1 + w t) exp(-w t), over 0.5 s, at servo period T.
double deviationFromEq15(double T) {
  const auto robot = shipped("puma560");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn(robot.tip, Eigen::Vector3d(0, 0, 0.1));
  SimTK::State s = stateAt(model, robot.nominal_q);
  TaskKinematics tk;
  computeTaskKinematics(model, s, point, tk);
  const Eigen::Vector3d e0(0.02, -0.01, 0.015);
  const double w = 20.0;
  OperationalSpaceGains gains;
  gains.kp = w * w;
  gains.kv = 2 * w;
  auto ctrl = std::make_shared<OperationalSpaceController>(point, holdTrajectory(tk.p_BP + e0, tk.R_BL), gains);
  ctrl->setRates(T, 0.0);  // parameters at every tick
  SimulationOptions options;
  options.duration = 0.5;
  options.output_period = 0.01;
  options.integrator.kind = IntegratorKind::CvodeAdams;
  options.integrator.rtol = 1e-10;
  options.integrator.atol = 1e-12;
  Simulation sim(model, robot.nominal_q, Eigen::VectorXd::Zero(6), options);
  sim.setController(ctrl);
  double worst = 0;
  const Eigen::Vector3d target = tk.p_BP + e0;
  sim.setRecorder([&](const Sample& smp) {
    TaskKinematics k;
    computeTaskKinematics(model, smp.state, point, k);
    const Eigen::Vector3d e = target - k.p_BP;
    const Eigen::Vector3d ideal = e0 * (1 + w * smp.t) * std::exp(-w * smp.t);
    worst = std::max(worst, (e - ideal).norm() / e0.norm());
  });
  EXPECT_TRUE(sim.run().completed);
  return worst;
}

TEST(OperationalSpaceController, ClosedLoopIsTheUnitMassSystemOfEquation15) {
  const double d1 = deviationFromEq15(1e-3), d2 = deviationFromEq15(2.5e-4);
  std::cout << "[ eq. 15: worst |e - e_ideal| / |e0| = " << d1 << " at 1 kHz, " << d2 << " at 4 kHz ]\n";
  EXPECT_LT(d1, 0.01);
  // The remaining deviation is the zero-order hold's: first order in the period.
  EXPECT_NEAR(d1 / d2, 4.0, 0.5);
}

// Scenario (c) in closed loop: the Panda holds its end-effector pose while a posture task
// pulls joints 1, 3 and 5 by 0.4 rad (a self-motion). The worst task error over 1 s measures
// how much the null-space torques leak into the task.
double taskErrorUnderPostureMotion(const NullSpaceInverse& kind, double* posture_progress) {
  const auto robot = shipped("panda");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn(robot.tip, Eigen::Vector3d(0, 0, 0.1));
  const Eigen::VectorXd q0 = robot.nominal_q + Eigen::VectorXd::LinSpaced(7, 0.05, 0.35);
  SimTK::State s = stateAt(model, q0);
  TaskKinematics tk;
  computeTaskKinematics(model, s, point, tk);
  OperationalSpaceGains gains;
  gains.kp = 400;
  gains.kv = 40;
  gains.kp_posture = 20;
  gains.kd_posture = 4;
  auto ctrl = std::make_shared<OperationalSpaceController>(point, holdTrajectory(tk.p_BP, tk.R_BL), gains,
                                                           GeneralizedSelection::parse("all-motion"),
                                                           Eigen::Matrix<double, 6, 1>::Zero(), kind);
  Eigen::VectorXd q_post = q0;
  q_post(0) += 0.4;
  q_post(2) += 0.4;
  q_post(4) += 0.4;
  ctrl->setPosture(q_post);
  ctrl->setRates(1e-3, 0.0);
  SimulationOptions options;
  options.duration = 1.0;
  options.output_period = 0.01;
  options.integrator.kind = IntegratorKind::CvodeAdams;
  options.integrator.rtol = 1e-9;
  options.integrator.atol = 1e-11;
  Simulation sim(model, q0, Eigen::VectorXd::Zero(7), options);
  sim.setController(ctrl);
  double worst = 0;
  Eigen::VectorXd q_end = q0;
  sim.setRecorder([&](const Sample& smp) {
    TaskKinematics k;
    computeTaskKinematics(model, smp.state, point, k);
    worst = std::max(worst, (k.p_BP - tk.p_BP).norm());
    q_end = model.q(smp.state);
  });
  EXPECT_TRUE(sim.run().completed);
  *posture_progress = (q_end - q0).norm() / (q_post - q0).norm();
  return worst;
}

TEST(OperationalSpaceController, PostureTaskDoesNotDisturbTheTaskOnlyWithJbar) {
  double moved_bar = 0, moved_pinv = 0, moved_dls = 0;
  const double e_bar = taskErrorUnderPostureMotion(NullSpaceInverse::dynamicallyConsistent(), &moved_bar);
  const double e_pinv = taskErrorUnderPostureMotion(NullSpaceInverse::pseudoInverse(), &moved_pinv);
  const double e_dls = taskErrorUnderPostureMotion(NullSpaceInverse::dampedLeastSquares(), &moved_dls);
  std::cout << "[ worst end-effector position error while the posture moves: Jbar " << e_bar << " m, J+ " << e_pinv
            << " m, DLS " << e_dls << " m; posture progress " << moved_bar << ", " << moved_pinv << ", " << moved_dls
            << " ]\n";
  EXPECT_GT(moved_bar, 0.1) << "the posture task must actually move the arm";
  EXPECT_GT(e_pinv, 1e3 * e_bar);
  EXPECT_GT(e_dls, 1e3 * e_bar);
}

// The slow layer through the kernel (the default) and through Simbody's operators gives the
// same closed loop: the Panda under a task and a posture task for 0.3 s, the joint trajectories
// of the two routes compared sample by sample.
std::vector<Eigen::VectorXd> pandaTrajectory(ModelRoute route, std::string* used) {
  const auto robot = shipped("panda");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn(robot.tip, Eigen::Vector3d(0, 0, 0.1));
  const Eigen::VectorXd q0 = robot.nominal_q + Eigen::VectorXd::LinSpaced(7, 0.05, 0.35);
  SimTK::State s = stateAt(model, q0);
  TaskKinematics tk;
  computeTaskKinematics(model, s, point, tk);
  OperationalSpaceGains gains;
  gains.kp_posture = 20;
  gains.kd_posture = 4;
  auto ctrl = std::make_shared<OperationalSpaceController>(point, holdTrajectory(tk.p_BP + Eigen::Vector3d(0.02, 0, -0.01), tk.R_BL), gains);
  ctrl->setPosture(q0 + Eigen::VectorXd::Constant(7, 0.2));
  ctrl->setRates(1e-3, 0.0);
  ctrl->setModelRoute(route);
  SimulationOptions options;
  options.duration = 0.3;
  options.output_period = 0.01;
  options.integrator.kind = IntegratorKind::CvodeAdams;
  options.integrator.rtol = 1e-10;
  options.integrator.atol = 1e-12;
  Simulation sim(model, q0, Eigen::VectorXd::Zero(7), options);
  sim.setController(ctrl);
  std::vector<Eigen::VectorXd> qs;
  sim.setRecorder([&](const Sample& smp) { qs.push_back(model.q(smp.state)); });
  EXPECT_TRUE(sim.run().completed);
  *used = ctrl->modelRouteInUse();
  return qs;
}

TEST(OperationalSpaceController, KernelAndSimbodyRoutesGiveTheSameClosedLoop) {
  std::string used_kernel, used_simbody;
  const std::vector<Eigen::VectorXd> a = pandaTrajectory(ModelRoute::Kernel, &used_kernel);
  const std::vector<Eigen::VectorXd> b = pandaTrajectory(ModelRoute::Simbody, &used_simbody);
  EXPECT_EQ(used_kernel, "kernel");
  EXPECT_EQ(used_simbody, "simbody");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 20u);
  double worst = 0, moved = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, (a[i] - b[i]).cwiseAbs().maxCoeff());
    moved = std::max(moved, (a[i] - a.front()).cwiseAbs().maxCoeff());
  }
  std::cout << "[ kernel vs Simbody slow layer: max |q difference| " << worst << " rad over 0.3 s; the arm moved " << moved << " rad ]\n";
  EXPECT_GT(moved, 0.01);
  EXPECT_LT(worst, 1e-8);
}

TEST(OperationalSpaceController, BadGainsAndSettingsAreRejected) {
  const OperationalPoint point = pointOn("link6");
  const TaskTrajectory hold = holdTrajectory(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  for (double bad : {-1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    OperationalSpaceGains g;
    g.kv = bad;
    EXPECT_THROW(OperationalSpaceController(point, hold, g), std::invalid_argument) << bad;
    OperationalSpaceGains h;
    h.k_limit = bad;
    EXPECT_THROW(OperationalSpaceController(point, hold, h), std::invalid_argument) << bad;
  }
  Eigen::Matrix<double, 6, 1> nan_force = Eigen::Matrix<double, 6, 1>::Zero();
  nan_force(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(OperationalSpaceController(point, hold, {}, GeneralizedSelection::parse("fz"), nan_force),
               std::invalid_argument);
  EXPECT_THROW(OperationalSpaceController(pointOn("link6", Eigen::Vector3d::Zero(), TaskSelection::position()), hold, {}),
               std::invalid_argument);
  EXPECT_THROW(OperationalSpaceController(point, TaskTrajectory(), {}), std::invalid_argument);
  EXPECT_THROW(circleTrajectory(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(), 0.1, 1.0,
                                Eigen::Matrix3d::Identity(), 0.0),
               std::invalid_argument);
  EXPECT_THROW(circleTrajectory(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), 0.1, 1.0,
                                Eigen::Matrix3d::Identity(), 0.0, -1.0),
               std::invalid_argument);
}

// The ramped circle (circleTrajectory's `ramp`): its velocity and acceleration are the central
// differences of its position and velocity (linear and angular: the rotation's increments as
// rotation vectors), it starts at rest with zero acceleration, and after the ramp it is the
// unramped circle delayed by ramp / 2.
TEST(CircleTrajectory, RampedCircleStartsAtRestAndItsDerivativesAreExact) {
  const Eigen::Vector3d c(0.2, -0.1, 0.4), axis = Eigen::Vector3d(0.3, 0.1, 1.0).normalized();
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const double T = 2.0, ramp = 0.8, r = 0.3, amp = 0.4;
  const TaskTrajectory ramped = circleTrajectory(c, axis, Eigen::Vector3d::UnitX(), r, T, R0, amp, ramp);
  const TaskTrajectory plain = circleTrajectory(c, axis, Eigen::Vector3d::UnitX(), r, T, R0, amp);
  const TaskReference at0 = ramped(0.0);
  EXPECT_LT(at0.velocity.norm(), 1e-15);
  EXPECT_LT(at0.acceleration.norm(), 1e-15);
  EXPECT_LT((at0.position - plain(0.0).position).norm(), 1e-15);
  const double h = 1e-5;
  for (double t : {0.05, 0.2, 0.4, 0.79, 0.8, 0.81, 1.3, 3.7}) {
    const TaskReference a = ramped(t), p = ramped(t + h), m = ramped(t - h);
    Eigen::Matrix<double, 6, 1> v_fd, a_fd;
    v_fd.head<3>() = (p.position - m.position) / (2 * h);
    const Eigen::AngleAxisd turn(p.rotation * m.rotation.transpose());
    v_fd.tail<3>() = turn.angle() * turn.axis() / (2 * h);
    a_fd = (p.velocity - m.velocity) / (2 * h);
    EXPECT_LT((v_fd - a.velocity).norm(), 1e-8 * (1 + a.velocity.norm())) << "t = " << t;
    // the acceleration jumps nowhere (the minimum-jerk rate has a continuous derivative)
    EXPECT_LT((a_fd - a.acceleration).norm(), 1e-6 * (1 + a.acceleration.norm())) << "t = " << t;
  }
  for (double t : {ramp, 1.5, 4.2}) {
    const TaskReference a = ramped(t), b = plain(t - ramp / 2);
    EXPECT_LT((a.position - b.position).norm(), 1e-12) << t;
    EXPECT_LT((a.velocity - b.velocity).norm(), 1e-12) << t;
    EXPECT_LT((a.acceleration - b.acceleration).norm(), 1e-12) << t;
    EXPECT_LT((a.rotation - b.rotation).norm(), 1e-12) << t;
  }
}

TEST(JointLimitPotential, GradientPushesAwayFromTheNearerLimit) {
  const auto robot = shipped("panda");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  Eigen::VectorXd q = robot.nominal_q;
  q(0) = 2.8973 - 0.05;   // 0.05 inside the upper limit, margin 0.2: pushed down by k * 0.15
  q(1) = -1.7628 + 0.1;   // 0.1 inside the lower limit: pushed up by k * 0.1
  const Eigen::VectorXd tau = jointLimitTorque(model, q, 100.0, 0.2);
  EXPECT_NEAR(tau(0), -100.0 * 0.15, 1e-9);
  EXPECT_NEAR(tau(1), 100.0 * 0.1, 1e-9);
  for (int j = 2; j < 7; ++j) EXPECT_EQ(tau(j), 0.0) << j;
  // It is -dU/dq: compare with central differences of U.
  auto U = [&](const Eigen::VectorXd& x) {
    double u = 0;
    const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
    for (int j = 0; j < 7; ++j) {
      const double rho = std::min(x(j) - lo(j), hi(j) - x(j));
      if (rho < 0.2) u += 0.5 * 100.0 * (0.2 - rho) * (0.2 - rho);
    }
    return u;
  };
  for (int j = 0; j < 2; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(7);
    e(j) = 1e-6;
    EXPECT_NEAR(tau(j), -(U(q + e) - U(q - e)) / 2e-6, 1e-6);
  }
}

TEST(JointLimitPotential, KeepsAPostureTaskOffTheLimitInClosedLoop) {
  // A posture task pulls joint 1 beyond its upper limit (the model has no limit stops): with
  // the potential in Gamma_0 the joint stays inside, and the end-effector task is not disturbed.
  const auto robot = shipped("panda");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn(robot.tip, Eigen::Vector3d(0, 0, 0.1));
  Eigen::VectorXd q0 = robot.nominal_q;
  q0(0) = 2.5;
  SimTK::State s = stateAt(model, q0);
  TaskKinematics tk;
  computeTaskKinematics(model, s, point, tk);
  auto run = [&](double k_limit, double* max_q1, double* max_task_error) {
    OperationalSpaceGains g;
    g.kp_posture = 30;
    g.kd_posture = 6;
    g.k_limit = k_limit;
    g.limit_margin = 0.3;
    auto ctrl = std::make_shared<OperationalSpaceController>(point, holdTrajectory(tk.p_BP, tk.R_BL), g);
    Eigen::VectorXd post = q0;
    post(0) = 3.4;
    ctrl->setPosture(post);
    SimulationOptions o;
    o.duration = 2.0;
    o.output_period = 0.01;
    o.integrator.kind = IntegratorKind::CvodeAdams;
    Simulation sim(model, q0, Eigen::VectorXd::Zero(7), o);
    sim.setController(ctrl);
    *max_q1 = -1e9;
    *max_task_error = 0;
    sim.setRecorder([&](const Sample& smp) {
      *max_q1 = std::max(*max_q1, model.q(smp.state)(0));
      TaskKinematics k;
      computeTaskKinematics(model, smp.state, point, k);
      *max_task_error = std::max(*max_task_error, (k.p_BP - tk.p_BP).norm());
    });
    EXPECT_TRUE(sim.run().completed);
  };
  double q1_free, e_free, q1_limited, e_limited;
  run(0.0, &q1_free, &e_free);
  run(400.0, &q1_limited, &e_limited);
  std::cout << "[ joint 1 maximum: " << q1_free << " rad without the potential, " << q1_limited
            << " rad with it (limit 2.8973); task error " << e_free << ", " << e_limited << " m ]\n";
  EXPECT_GT(q1_free, 2.8973);
  EXPECT_LT(q1_limited, 2.8973);
  EXPECT_LT(e_limited, 1e-5);
}

// The controller takes what a real robot gives (t, q, qdot, a wrench) and keeps nothing from
// earlier ticks that reset() does not clear: after ticks elsewhere and a reset, a tick gives the
// torque of a fresh controller. And an estimate model set after the first tick is used at the
// next one (it was silently ignored on the kernel route before #17).
TEST(OperationalSpaceController, ResetForgetsEarlierTicksAndALateEstimateIsUsed) {
  const auto robot = shipped("panda");
  const auto model = std::make_shared<const RobotModel>(RobotModel::fromUrdfFile(robot.urdf_path));
  const OperationalPoint point = pointOn(robot.tip, Eigen::Vector3d(0, 0, 0.1));
  const Eigen::VectorXd q0 = robot.nominal_q + Eigen::VectorXd::LinSpaced(7, 0.05, 0.35);
  const Eigen::VectorXd q1 = q0 + Eigen::VectorXd::Constant(7, 0.1), qd = Eigen::VectorXd::LinSpaced(7, -0.3, 0.3);
  SimTK::State s = stateAt(*model, q0);
  TaskKinematics tk;
  computeTaskKinematics(*model, s, point, tk);
  OperationalSpaceGains gains;
  gains.decoupled = false;  // Lambda frozen at the first tick: hidden state that reset() must clear
  gains.kp_posture = 20;
  auto make = [&] {
    auto c = std::make_shared<OperationalSpaceController>(point, holdTrajectory(tk.p_BP + Eigen::Vector3d(0.02, 0, 0), tk.R_BL), gains);
    c->setRates(1e-3, 5e-3);
    return c;
  };
  const ControllerContext at0{*model, 0.0, q0, qd, Eigen::VectorXd()}, at1{*model, 0.004, q1, -qd, Eigen::VectorXd()};
  Eigen::VectorXd fresh, used, again;
  make()->servo(at0, fresh);
  auto c = make();
  c->servo(at1, used);
  c->servo(at1, used);
  c->servo(at0, again);
  EXPECT_FALSE(matricesNear(again, fresh, 1e-6)) << "earlier ticks left nothing behind: the test cannot tell";
  c->reset();
  c->servo(at0, again);
  EXPECT_TRUE(matricesNear(again, fresh, 0.0));
  // A 30 % heavier estimate, set after the first tick, changes the next tick's torque.
  InertialEdit heavy;
  heavy.scale = 1.3;
  auto estimate = std::make_shared<const RobotModel>(RobotModel::fromUrdfFile(robot.urdf_path).withInertialEdit(heavy));
  gains.decoupled = true;  // Lambda from the estimate at every slow tick
  auto late = make();
  Eigen::VectorXd before, after, reference;
  late->servo(at0, before);
  late->setEstimateModel(estimate);
  late->updateParameters(at0);  // the next slow tick, as the simulation runs it
  late->servo(at0, after);
  auto early = make();
  early->setEstimateModel(estimate);
  early->servo(at0, reference);
  // The two-rate servo's mu comes from the velocity coefficients Pi (polarization): equal to the
  // single-rate tick's mu up to rounding.
  EXPECT_TRUE(matricesNear(after, reference, 1e-12));
  EXPECT_FALSE(matricesNear(after, before, 1e-3));
}

// Paper §4 (Fig. 4): the slow layer stores the configuration-only coefficients; the servo applies
// them to the velocity it measures. A servo tick at the slow layer's q but another qdot must then
// give the torque a single-rate tick computes at that (q, qdot) from mu evaluated directly, while
// holding mu from the slow tick (velocity_terms = held) gives another torque.
TEST(TwoRateServo, FactoredVelocityTermsAreMuAtTheServoTicksVelocity) {
  for (const std::string name : {"puma560", "panda"}) {
    SCOPED_TRACE(name);
    const auto robot = shipped(name);
    const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
    const int n = model.nv();
    const OperationalPoint point = pointOn(robot.tip, Eigen::Vector3d(0, 0, 0.1));
    const Eigen::VectorXd q = robot.nominal_q + Eigen::VectorXd::LinSpaced(n, 0.05, 0.3);
    const Eigen::VectorXd qd_slow = Eigen::VectorXd::LinSpaced(n, -0.4, 0.5), qd_fast = Eigen::VectorXd::LinSpaced(n, 1.2, -0.9);
    SimTK::State s = stateAt(model, q);
    TaskKinematics tk;
    computeTaskKinematics(model, s, point, tk);
    const TaskTrajectory hold = holdTrajectory(tk.p_BP + Eigen::Vector3d(0.01, -0.02, 0.01), tk.R_BL);
    // The kernel route finds Pi by the kernel's velocity passes, the Simbody route by polarizing
    // the model's mu: both must give the single-rate torque.
    for (const ModelRoute route : {ModelRoute::Kernel, ModelRoute::Simbody}) {
      SCOPED_TRACE(toString(route));
      auto make = [&](double parameter_period, bool factored) {
        OperationalSpaceGains gains;
        gains.factor_velocity_terms = factored;
        auto c = std::make_shared<OperationalSpaceController>(point, hold, gains);
        c->setRates(1e-3, parameter_period);
        c->setModelRoute(route);
        return c;
      };
      const ControllerContext slow{model, 0.0, q, qd_slow, Eigen::VectorXd()}, fast{model, 0.0, q, qd_fast, Eigen::VectorXd()};
      Eigen::VectorXd factored, held, single, unused;
      auto two_rate = make(1e-2, true), two_rate_held = make(1e-2, false);
      for (auto* c : {&two_rate, &two_rate_held}) {
        (*c)->updateParameters(slow);
        (*c)->servo(slow, unused);
      }
      EXPECT_EQ(two_rate->modelRouteInUse(), toString(route));
      two_rate->servo(fast, factored);
      two_rate_held->servo(fast, held);
      make(0.0, true)->servo(fast, single);
      EXPECT_TRUE(matricesNear(factored, single, 1e-10));
      EXPECT_FALSE(matricesNear(held, single, 1e-4)) << "mu held from the slow tick: the test cannot see mu";
    }
  }
}

}  // namespace
}  // namespace opspace::test
