// Dextrous dynamic coordination (toolkit/control/dextrous_coordination, paper section 6.1):
//   the null-space torque of eq. 32 changes no task acceleration, with Simbody's forward
//   dynamics as the route (round-off), at random states of every shipped macro/mini system;
//   eq. 30's gradient against central differences of V;
//   in closed loop on the planar 3R-on-3R circle, the mini's deviation from mid-range falls
//   with the coordination and grows past the joint limits without it, while the tracking error
//   stays at the sampling floor either way (it shrinks with the servo period);
//   the decoupled mode (the potential as a desired acceleration of the mini's joints, a second
//   level below the task) leaves the task acceleration alone and gives the mini's joints
//   exactly their desired acceleration wherever the null space reaches them (Simbody's forward
//   dynamics as the route), and in closed loop the mini follows the closed-form critically
//   damped motion towards its target while the task error stays at the floor.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

#include <opspace/control/dextrous_coordination.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/sim/simulation.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

Eigen::VectorXd taskAcceleration(const RobotModel& model, SimTK::State s, const OperationalPoint& point,
                                 const Eigen::VectorXd& tau) {
  model.setJointForces(s, tau);
  model.system().realize(s, SimTK::Stage::Acceleration);
  TaskKinematics tk;
  computeTaskKinematics(model, s, point, tk);
  return tk.J * model.qddot(s) + tk.Jdot_qdot;
}

// The model at each tick through the kernel (the default) or Simbody's operators: the same
// torque on every shipped macro/mini system at random states.
TEST(DextrousCoordination, KernelAndSimbodyRoutesGiveTheSameTorque) {
  for (const auto& shipped : loadShippedMacroMini()) {
    const MacroMiniModel mm = loadMacroMini(shipped);
    const RobotModel& model = *mm.model;
    const OperationalPoint point = shipped.operationalPoint();
    RandomConfigurations rnd;
    DextrousGains gains;
    gains.k_dextrous = 30.0;
    for (int k = 0; k < 5; ++k) {
      // q̇ before q: a call's arguments are evaluated in no fixed order, and these are the draws gcc made.
      const Eigen::VectorXd drawn_qd = rnd.qdot(model);
      const Eigen::VectorXd drawn_q = rnd.q(model);
      const SimTK::State s = stateAt(model, drawn_q, drawn_qd);
      const TaskTrajectory hold = holdTrajectory(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Matrix3d::Identity());
      const ControllerContext ctx{model, 0.0, model.q(s), model.qdot(s), Eigen::VectorXd()};
      DextrousCoordinationController by_kernel(point, hold, mm.partition.mini, gains), by_simbody(point, hold, mm.partition.mini, gains);
      by_simbody.setModelRoute(ModelRoute::Simbody);
      Eigen::VectorXd tau_k, tau_s;
      by_kernel.servo(ctx, tau_k);
      by_simbody.servo(ctx, tau_s);
      EXPECT_EQ(by_kernel.modelRouteInUse(), "kernel") << shipped.name;
      EXPECT_EQ(by_simbody.modelRouteInUse(), "simbody") << shipped.name;
      const OperationalSpaceModel osm = osmAt(model, s, point);
      // Independent routes to A, b, g and J: their round-off passes through Lambda and Jbar,
      // so the torques agree to a relative 1e-10, not to the last bit.
      EXPECT_TRUE(matricesNear(tau_k, tau_s, 1e-10 * std::max(1.0, osm.cond_Lambda_inv / 100), 1e-10)) << shipped.name;
    }
  }
}

TEST(DextrousCoordination, NullSpaceTorqueChangesNoTaskAcceleration) {
  for (const auto& shipped : loadShippedMacroMini()) {
    const MacroMiniModel mm = loadMacroMini(shipped);
    const RobotModel& model = *mm.model;
    const OperationalPoint point = shipped.operationalPoint();
    RandomConfigurations rnd;
    for (int k = 0; k < 10; ++k) {
      // q̇ before q: a call's arguments are evaluated in no fixed order, and these are the draws gcc made.
      const Eigen::VectorXd drawn_qd = rnd.qdot(model);
      const Eigen::VectorXd drawn_q = rnd.q(model);
      const SimTK::State s = stateAt(model, drawn_q, drawn_qd);
      const TaskTrajectory hold = holdTrajectory(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Matrix3d::Identity());
      DextrousGains without, with;
      with.k_dextrous = 30.0;
      with.k_limit = 40.0;
      with.limit_margin = 0.5;
      Eigen::VectorXd tau0, tau1;
      const ControllerContext ctx{model, 0.0, model.q(s), model.qdot(s), Eigen::VectorXd()};
      DextrousCoordinationController(point, hold, mm.partition.mini, without).servo(ctx, tau0);
      DextrousCoordinationController c1(point, hold, mm.partition.mini, with);
      c1.servo(ctx, tau1);
      ASSERT_GT((tau1 - tau0).norm(), 1e-3) << shipped.name;  // the coordination does act
      const Eigen::VectorXd a0 = taskAcceleration(model, s, point, tau0), a1 = taskAcceleration(model, s, point, tau1);
      const OperationalSpaceModel osm = osmAt(model, s, point);
      // The controller's N^T comes from the kernel and the accelerations from Simbody's forward
      // dynamics: the two models differ by round-off in A, which the leak J A^-1 dN^T dtau
      // amplifies by cond(A) and by |J A^-1|.
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd_A(osm.joint.A);
      const double cond_A = svd_A.singularValues()(0) / svd_A.singularValues()(svd_A.singularValues().size() - 1);
      const double JAinv = (osm.task.J * osm.joint.A.inverse()).norm();
      const double leak = roundoff(model.nv(), cond_A) * JAinv * (tau1 - tau0).norm();
      EXPECT_TRUE(matricesNear(a1, a0, 0, roundoff(model.nv(), osm.cond_Lambda_inv) * (1 + (tau1 - tau0).norm()) + leak))
          << shipped.name << " a0 " << a0.transpose() << " a1 " << a1.transpose() << " cond(A) " << cond_A << " |J A^-1| " << JAinv;
      // eq. 30-31: -grad V against central differences of V = k_d sum (q_i - mid_i)^2.
      const Eigen::VectorXd q = model.q(s), lo = model.lowerLimits(), hi = model.upperLimits();
      auto V = [&](const Eigen::VectorXd& x) {
        double v = 0;
        for (int i : mm.partition.mini) v += with.k_dextrous * std::pow(x(i) - 0.5 * (lo(i) + hi(i)), 2);
        return v;
      };
      const Eigen::VectorXd grad = c1.dextrousTorque(model, q);
      for (Eigen::Index j = 0; j < q.size(); ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp(j) += 1e-6;
        qm(j) -= 1e-6;
        EXPECT_NEAR(grad(j), -(V(qp) - V(qm)) / 2e-6, 1e-6) << shipped.name << " joint " << j;
      }
    }
  }
}

struct CircleRun {
  double dev_start = 0, dev_max = 0, dev_end = 0, dev_second_half_max = 0, e_late = 0;
  bool completed = false;
};

CircleRun planarCircle(double k_dextrous, double servo_rate, double duration) {
  const MacroMiniModel mm = loadMacroMini(findShippedMacroMini("planar_3r_on_3r"));
  const RobotModel& model = *mm.model;
  const OperationalPoint point = mm.shipped.operationalPoint();
  Eigen::VectorXd q0(6);
  q0 << 0.3, 0.9, 0.6, 1.0, -0.9, 0.8;  // the mini two thirds of the way to its limits
  TaskKinematics tk;
  computeTaskKinematics(model, stateAt(model, q0), point, tk);
  DextrousGains g;
  g.k_dextrous = k_dextrous;
  auto ctrl = std::make_shared<DextrousCoordinationController>(
      point, circleTrajectory(tk.p_BP - Eigen::Vector3d(0.6, 0, 0), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), 0.6, 4.0, tk.R_BL, 0.0),
      mm.partition.mini, g);
  ctrl->setRates(1.0 / servo_rate);
  SimulationOptions so;
  so.duration = duration;
  so.output_period = 0.01;
  so.integrator.kind = IntegratorKind::CvodeBdf;
  so.integrator.rtol = 1e-9;
  so.integrator.atol = 1e-11;
  Simulation sim(model, q0, Eigen::VectorXd::Zero(6), so);
  sim.setController(ctrl);
  CircleRun r;
  sim.setRecorder([&](const Sample& smp) {  // after the tick at smp.t
    const Eigen::VectorXd d = ctrl->diagnostics();
    const double dev = d(1), e = d(0);
    if (smp.t == 0.0) r.dev_start = dev;
    r.dev_max = std::max(r.dev_max, dev);
    r.dev_end = dev;
    if (smp.t >= duration / 2) r.dev_second_half_max = std::max(r.dev_second_half_max, dev);
    if (smp.t >= 1.0) r.e_late = std::max(r.e_late, e);
  });
  r.completed = sim.run().completed;
  return r;
}

TEST(DextrousCoordination, MiniDeviationFallsWithCoordinationAndTrackingIsUnchanged) {
  const CircleRun with = planarCircle(20.0, 1000.0, 6.0), without = planarCircle(0.0, 1000.0, 6.0);
  ASSERT_TRUE(with.completed);
  ASSERT_TRUE(without.completed);
  EXPECT_NEAR(with.dev_start, 2.0 / 3.0, 1e-9);
  EXPECT_LE(with.dev_max, with.dev_start + 1e-9);             // never further than at the start
  EXPECT_LT(with.dev_second_half_max, 0.6 * with.dev_start);  // and it comes down
  EXPECT_GT(without.dev_max, 1.0);                            // without: past a joint limit
  // Tracking: the same order with and without (the sampling floor at 1 kHz), and it falls with
  // the servo period, i.e. it is the zero-order hold, not a leak of the projection.
  EXPECT_LT(with.e_late, 3e-3);
  EXPECT_LT(without.e_late, 3e-3);
  const CircleRun fast = planarCircle(20.0, 4000.0, 2.0);
  EXPECT_LT(fast.e_late, 0.25 * with.e_late);
}

// Decoupled coordination at random states of every shipped system: Simbody's forward dynamics
// under the controller's torque gives the task the same acceleration as without coordination,
// and gives the mini's joints qddot* = -2 k_d (q - q*) - kd_null qdot wherever the null space
// of the task reaches all of them (S N of full row rank). planar_3r_on_xy's null space (2) is
// smaller than its mini (3): there the level is rank deficient and only the task is checked.
TEST(DextrousCoordination, DecoupledModeGivesTheMiniItsAccelerationAndLeavesTheTask) {
  for (const auto& shipped : loadShippedMacroMini()) {
    const MacroMiniModel mm = loadMacroMini(shipped);
    const RobotModel& model = *mm.model;
    const OperationalPoint point = shipped.operationalPoint();
    RandomConfigurations rnd;
    int exact = 0;
    for (int k = 0; k < 10; ++k) {
      const Eigen::VectorXd drawn_qd = rnd.qdot(model);
      const Eigen::VectorXd drawn_q = rnd.q(model);
      const SimTK::State s = stateAt(model, drawn_q, drawn_qd);
      const TaskTrajectory hold = holdTrajectory(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Matrix3d::Identity());
      DextrousGains without, with;
      with.coordination = DextrousCoordination::Decoupled;
      with.k_dextrous = 12.5;
      with.kd_null = 10.0;
      Eigen::VectorXd tau0, tau1;
      const ControllerContext ctx{model, 0.0, model.q(s), model.qdot(s), Eigen::VectorXd()};
      DextrousCoordinationController(point, hold, mm.partition.mini, without).servo(ctx, tau0);
      DextrousCoordinationController c1(point, hold, mm.partition.mini, with);
      c1.servo(ctx, tau1);
      ASSERT_GT((tau1 - tau0).norm(), 1e-6) << shipped.name;
      const OperationalSpaceModel osm = osmAt(model, s, point);
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd_A(osm.joint.A);
      const double cond_A = svd_A.singularValues()(0) / svd_A.singularValues()(svd_A.singularValues().size() - 1);
      const double JAinv = (osm.task.J * osm.joint.A.inverse()).norm();
      const Eigen::VectorXd a0 = taskAcceleration(model, s, point, tau0), a1 = taskAcceleration(model, s, point, tau1);
      EXPECT_TRUE(matricesNear(a1, a0, 0, roundoff(model.nv(), osm.cond_Lambda_inv) * (1 + (tau1 - tau0).norm()) +
                                              roundoff(model.nv(), cond_A) * JAinv * (tau1 - tau0).norm()))
          << shipped.name << " a0 " << a0.transpose() << " a1 " << a1.transpose();
      // The mini's joints: is the null space reaching them? rank of S N (N = I - Jbar J).
      const Eigen::Index n = model.nv(), m = static_cast<Eigen::Index>(mm.partition.mini.size());
      const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(n, n) - *osm.Jbar * osm.task.J;
      Eigen::MatrixXd SN(m, n);
      for (Eigen::Index a = 0; a < m; ++a) SN.row(a) = N.row(mm.partition.mini[static_cast<size_t>(a)]);
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd_SN(SN);
      const Eigen::VectorXd sv = svd_SN.singularValues();
      if (sv(m - 1) < 1e-6 * sv(0)) {
        EXPECT_EQ(shipped.name, "planar_3r_on_xy") << "the null space misses a mini joint at sample " << k;
        continue;
      }
      ++exact;
      SimTK::State s1 = s;
      model.setJointForces(s1, tau1);
      model.system().realize(s1, SimTK::Stage::Acceleration);
      const Eigen::VectorXd qdd = model.qddot(s1), q = model.q(s), qd = model.qdot(s);
      const Eigen::VectorXd q_star = c1.posture(model);
      for (Eigen::Index a = 0; a < m; ++a) {
        const int i = mm.partition.mini[static_cast<size_t>(a)];
        const double want = -2.0 * with.k_dextrous * (q(i) - q_star(a)) - with.kd_null * qd(i);
        // Lambda of the mini's level is the inverse of S N A^-1 N^T S^T, whose condition (the
        // heavy macro against the light mini) multiplies the round-off of the route.
        const double cond_level = (sv(0) * sv(0)) / (sv(m - 1) * sv(m - 1));
        EXPECT_NEAR(qdd(i), want, roundoff(model.nv(), cond_A * cond_level) * (1 + std::abs(want) + qd.norm() * qd.norm()))
            << shipped.name << " sample " << k << " mini joint " << a;
      }
    }
    if (shipped.name != "planar_3r_on_xy") {
      EXPECT_GE(exact, 8) << shipped.name;
    }
  }
}

// In closed loop on the shipped planar circle (its decoupled gains, target and ramp): the
// mini's joints follow the closed form of qddot = -w^2 e - 2 w edot (w^2 = 2 k_d, critically
// damped), e(t) = e0 (1 + w t) exp(-w t) from rest, to within the 1 kHz hold; the task error
// stays below 1e-4 m at every sample (without coordination the mini passes its limits).
TEST(DextrousCoordination, DecoupledMiniFollowsTheCriticallyDampedClosedForm) {
  const MacroMiniModel mm = loadMacroMini(findShippedMacroMini("planar_3r_on_3r"));
  const RobotModel& model = *mm.model;
  const OperationalPoint point = mm.shipped.operationalPoint();
  Eigen::VectorXd q0(6);
  q0 << 0.3, 0.9, 0.6, 1.0, -0.9, -0.9;
  TaskKinematics tk;
  computeTaskKinematics(model, stateAt(model, q0), point, tk);
  DextrousGains g;
  g.coordination = DextrousCoordination::Decoupled;
  g.k_dextrous = 12.5;
  g.kd_null = 10.0;
  g.target = {0.0, -0.8, 0.0};
  const Eigen::Vector3d u = Eigen::Vector3d(0.43, 0.91, 0.0).normalized();
  auto ctrl = std::make_shared<DextrousCoordinationController>(
      point, circleTrajectory(tk.p_BP - 0.6 * u, Eigen::Vector3d::UnitZ(), u, 0.6, 4.0, tk.R_BL, 0.0, 1.0), mm.partition.mini, g);
  ctrl->setRates(1e-3);
  SimulationOptions so;
  so.duration = 3.0;
  so.output_period = 0.01;
  so.integrator.kind = IntegratorKind::CvodeBdf;
  so.integrator.rtol = 1e-9;
  so.integrator.atol = 1e-11;
  Simulation sim(model, q0, Eigen::VectorXd::Zero(6), so);
  sim.setController(ctrl);
  const double w = std::sqrt(2.0 * g.k_dextrous);
  double worst_follow = 0, worst_e = 0;
  long samples = 0;
  sim.setRecorder([&](const Sample& smp) {
    const Eigen::VectorXd q = model.q(smp.state);
    for (size_t a = 0; a < 3; ++a) {
      const int i = mm.partition.mini[a];
      const double e0 = q0(i) - g.target[a];
      worst_follow = std::max(worst_follow, std::abs((q(i) - g.target[a]) - e0 * (1 + w * smp.t) * std::exp(-w * smp.t)));
    }
    worst_e = std::max(worst_e, ctrl->diagnostics()(0));
    ++samples;
  });
  ASSERT_TRUE(sim.run().completed);
  EXPECT_GT(samples, 290);
  // The hold delays the torque by up to one period T: relative to e0 = 1 rad the motion then
  // differs by about w T e0 = 5e-3 rad at most; 1e-2 allows twice that.
  EXPECT_LT(worst_follow, 1e-2) << worst_follow;
  EXPECT_LT(worst_e, 1e-4);
}

TEST(DextrousCoordination, BadGainsAndMissingLimitsAreRejected) {
  const MacroMiniModel mm = loadMacroMini(findShippedMacroMini("planar_3r_on_3r"));
  const TaskTrajectory hold = holdTrajectory(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  DextrousGains g;
  g.k_dextrous = -1;
  EXPECT_THROW(DextrousCoordinationController(mm.shipped.operationalPoint(), hold, mm.partition.mini, g), std::invalid_argument);
  g = DextrousGains();
  g.limit_margin = 0;
  EXPECT_THROW(DextrousCoordinationController(mm.shipped.operationalPoint(), hold, mm.partition.mini, g), std::invalid_argument);
  EXPECT_THROW(DextrousCoordinationController(mm.shipped.operationalPoint(), hold, {}, DextrousGains()), std::invalid_argument);
  g = DextrousGains();
  g.target = {0.0, 0.5};  // three mini coordinates
  EXPECT_THROW(DextrousCoordinationController(mm.shipped.operationalPoint(), hold, mm.partition.mini, g), std::invalid_argument);
  g.target = {0.0, 0.5, std::nan("")};
  EXPECT_THROW(DextrousCoordinationController(mm.shipped.operationalPoint(), hold, mm.partition.mini, g), std::invalid_argument);
  DextrousCoordinationController c(mm.shipped.operationalPoint(), hold, {7}, DextrousGains());
  EXPECT_THROW(c.dextrousTorque(*mm.model, Eigen::VectorXd::Zero(6)), std::invalid_argument);
}

}  // namespace
}  // namespace opspace::test
