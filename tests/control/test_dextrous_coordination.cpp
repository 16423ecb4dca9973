// Dextrous dynamic coordination (toolkit/control/dextrous_coordination, paper section 6.1):
//   the null-space torque of eq. 32 changes no task acceleration, with Simbody's forward
//   dynamics as the route (round-off), at random states of every shipped macro/mini system;
//   eq. 30's gradient against central differences of V;
//   in closed loop on the planar 3R-on-3R circle, the mini's deviation from mid-range falls
//   with the coordination and grows past the joint limits without it, while the tracking error
//   stays at the sampling floor either way (it shrinks with the servo period).

#include <Simbody.h>
#include <gtest/gtest.h>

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
  DextrousCoordinationController c(mm.shipped.operationalPoint(), hold, {7}, DextrousGains());
  EXPECT_THROW(c.dextrousTorque(*mm.model, Eigen::VectorXd::Zero(6)), std::invalid_argument);
}

}  // namespace
}  // namespace opspace::test
