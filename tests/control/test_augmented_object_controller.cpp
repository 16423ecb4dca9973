// The augmented-object controller (toolkit/control/augmented_object_controller, eqs. 37-39) on
// the real closed chain (two planar 3R arms holding a box in a vertical plane, Simbody welds,
// CVODE BDF): the object's error follows the unit-mass response of eq. 39; a commanded squeeze
// is transmitted to the object exactly and moves nothing; the grasp wrenches read from the
// arms' equations of motion balance the object's Newton-Euler equations; and the minimum-effort
// split costs less effort than the naive equal split for the same motion.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "control/augmented_object_controller.hpp"
#include "multi_arm_systems.hpp"
#include "opspace/augmented_object_model.hpp"
#include "opspace/task_jacobian.hpp"
#include "sim/simulation.hpp"

namespace opspace::test {
namespace {

struct HoldRun {
  bool completed = false;
  double eq39_deviation = 0, constraint_error = 0, effort = 0, final_error = 0;
};

HoldRun holdWithOffset(ForceSplit split, double squeeze, double servo_rate) {
  const ShippedMultiArm s = findShippedMultiArm("two_planar_3r");
  MultiArmSystem sys = composeMultiArm(s.spec);
  ModelOptions options = sys.options;
  options.gravity = s.gravity;
  const RobotModel model = RobotModel::fromUrdfString(sys.urdf_xml, s.name, options);
  const Eigen::VectorXd q0 = assembleMultiArm(model, sys, s.spec, s.R_WO, s.p_WO);
  SimTK::State st = model.defaultState();
  model.setState(st, q0, Eigen::VectorXd::Zero(model.nv()));
  const AugmentedObjectModel m0 = computeAugmentedObjectModel(model, st, s.spec, sys, s.task);
  const Eigen::Vector3d e0(0.03, -0.02, 0.0);
  const double w = 10.0;
  AugmentedObjectGains g;
  g.kp = w * w;
  g.kv = 2 * w;
  g.split = split;
  if (squeeze != 0) g.squeeze = {SqueezePair{0, 1, squeeze}};
  auto ctrl = std::make_shared<AugmentedObjectController>(s.spec, sys, s.task, holdTrajectory(m0.p_P + e0, m0.R_O), g);
  ctrl->setRates(1.0 / servo_rate);
  SimulationOptions so;
  so.duration = 1.0;
  so.output_period = 0.01;
  so.integrator.kind = IntegratorKind::CvodeBdf;
  so.integrator.rtol = 1e-9;
  so.integrator.atol = 1e-11;
  Simulation sim(model, q0, Eigen::VectorXd::Zero(model.nv()), so);
  sim.setController(ctrl);
  HoldRun r;
  sim.setRecorder([&](const Sample& smp) {
    SimTK::State x = smp.state;
    model.system().realize(x, SimTK::Stage::Acceleration);
    const AugmentedObjectModel m = computeAugmentedObjectModel(model, x, s.spec, sys, s.task);
    const Eigen::Vector2d e = (m0.p_P + e0 - m.p_P).head<2>();
    const Eigen::Vector2d ideal = e0.head<2>() * (1 + w * smp.t) * std::exp(-w * smp.t);
    r.eq39_deviation = std::max(r.eq39_deviation, (e - ideal).norm() / e0.norm());
    r.final_error = e.norm();
    r.constraint_error = std::max(r.constraint_error, x.getQErr().normInf());
    r.effort += ctrl->diagnostics()(2) * so.output_period;
  });
  r.completed = sim.run().completed;
  return r;
}

TEST(AugmentedObjectController, ObjectBehavesAsTheUnitMassOfEq39WithOrWithoutASqueeze) {
  const HoldRun r = holdWithOffset(ForceSplit::MinimumEffort, 10.0, 1000.0);
  ASSERT_TRUE(r.completed);
  std::cout << "eq. 39 deviation " << r.eq39_deviation << ", constraint error " << r.constraint_error << "\n";
  EXPECT_LT(r.eq39_deviation, 0.02);  // 1 kHz sampling; shrinks with the servo period (below)
  EXPECT_LT(r.final_error, 1e-4);
  EXPECT_LT(r.constraint_error, 1e-8);
  const HoldRun fast = holdWithOffset(ForceSplit::MinimumEffort, 10.0, 4000.0);
  EXPECT_LT(fast.eq39_deviation, 0.5 * r.eq39_deviation);
  // The squeeze does not disturb the motion: the same response without it.
  const HoldRun loose = holdWithOffset(ForceSplit::MinimumEffort, 0.0, 1000.0);
  EXPECT_NEAR(loose.eq39_deviation, r.eq39_deviation, 0.05 * r.eq39_deviation);  // within the sampling effect
}

// The grasp wrenches read from the arms' own equations of motion against the object's own
// Newton-Euler balance: sum of grasp wrenches + gravity = Lambda_L xddot + mu_L at P.
TEST(AugmentedObjectController, WeldWrenchesBalanceTheObjectsNewtonEuler) {
  for (const auto& s : loadShippedMultiArm()) {
    const MultiArmSystem sys = composeMultiArm(s.spec);
    ModelOptions options = sys.options;
    options.gravity = s.gravity;
    const RobotModel model = RobotModel::fromUrdfString(sys.urdf_xml, s.name, options);
    const Eigen::VectorXd q = assembleMultiArm(model, sys, s.spec, s.R_WO, s.p_WO);
    SimTK::State st = model.defaultState();
    Eigen::VectorXd qdot = Eigen::VectorXd::LinSpaced(model.nv(), -0.5, 0.7);
    model.setState(st, q, qdot);
    model.system().projectU(st, 1e-13);
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.nv());  // the arms' joints only: the object is unactuated
    for (size_t k = 0; k < s.spec.arms.size(); ++k)
      for (int c : armCoordinates(model, sys, k)) tau(c) = 2.0 - 0.5 * c;
    model.setJointForces(st, tau);
    model.system().realize(st, SimTK::Stage::Acceleration);
    const AugmentedObjectModel m = computeAugmentedObjectModel(model, st, s.spec, sys, s.task);
    OperationalPoint P;
    P.link = sys.object_link;
    P.p_L = s.spec.object.point;
    P.task = s.task;
    TaskKinematics tk;
    computeTaskKinematics(model, st, P, tk);
    const Eigen::VectorXd xddot = tk.J * model.qddot(st) + tk.Jdot_qdot;
    const AugmentedObjectController reader(s.spec, sys, s.task, holdTrajectory(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()),
                                           AugmentedObjectGains());
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(s.task.size());
    for (const auto& w : reader.measuredGraspWrenches(model, st)) sum += w;
    const Eigen::VectorXd lhs = m.object.Lambda * xddot + m.object.mu + m.object.p;  // what the grasps must supply
    EXPECT_LT((sum - lhs).norm(), 1e-9 * (1 + lhs.norm())) << s.name << " grasps " << sum.transpose() << " needed " << lhs.transpose();
  }
}

// At one state, with Simbody's constrained solution as the route: adding a 10 N squeeze to the
// command changes the forces the arms transmit to the object by exactly the virtual-linkage
// pair (tension 10 N along the grasp line, zero net), and leaves the object's acceleration alone.
TEST(AugmentedObjectController, CommandedSqueezeIsTransmittedExactlyAndMovesNothing) {
  const ShippedMultiArm s = findShippedMultiArm("two_planar_3r");
  const MultiArmSystem sys = composeMultiArm(s.spec);
  ModelOptions options = sys.options;
  options.gravity = s.gravity;
  const RobotModel model = RobotModel::fromUrdfString(sys.urdf_xml, s.name, options);
  const Eigen::VectorXd q = assembleMultiArm(model, sys, s.spec, s.R_WO, s.p_WO);
  SimTK::State st = model.defaultState();
  model.setState(st, q, Eigen::VectorXd::LinSpaced(model.nv(), -0.4, 0.6));
  model.system().projectU(st, 1e-13);
  model.system().realize(st, SimTK::Stage::Acceleration);
  const AugmentedObjectModel m = computeAugmentedObjectModel(model, st, s.spec, sys, s.task);
  auto respond = [&](double tension) {
    AugmentedObjectGains g;
    if (tension != 0) g.squeeze = {SqueezePair{0, 1, tension}};
    AugmentedObjectController c(s.spec, sys, s.task, holdTrajectory(m.p_P + Eigen::Vector3d(0.01, 0, 0), m.R_O), g);
    const ControllerContext ctx{model, st, 0.0, model.q(st), model.qdot(st), Eigen::VectorXd()};
    Eigen::VectorXd tau;
    c.servo(ctx, tau);
    SimTK::State x = st;
    model.setJointForces(x, tau);
    model.system().realize(x, SimTK::Stage::Acceleration);
    return std::pair{c.measuredGraspWrenches(model, x), Eigen::VectorXd(model.qddot(x))};
  };
  const auto [loose, qdd0] = respond(0.0);
  const auto [tight, qdd1] = respond(10.0);
  std::vector<Eigen::VectorXd> delta;
  for (size_t k = 0; k < loose.size(); ++k) delta.push_back(tight[k] - loose[k]);
  EXPECT_LT((delta[0] + delta[1]).norm(), 1e-9);
  const auto pair = internalWrenches(m.grasp_points, m.p_P, {SqueezePair{0, 1, 10.0}}, s.task);
  for (size_t k = 0; k < 2; ++k) EXPECT_LT((delta[k] - pair[k]).norm(), 1e-8) << delta[k].transpose() << " vs " << pair[k].transpose();
  // The object's motion is the same (the arms may move differently only in their null space: none here).
  EXPECT_LT((qdd1 - qdd0).norm(), 1e-8);
}

TEST(AugmentedObjectController, MinimumEffortCostsLessThanTheEqualSplit) {
  const HoldRun min_effort = holdWithOffset(ForceSplit::MinimumEffort, 0.0, 1000.0);
  const HoldRun equal = holdWithOffset(ForceSplit::EqualSplit, 0.0, 1000.0);
  ASSERT_TRUE(min_effort.completed);
  ASSERT_TRUE(equal.completed);
  std::cout << "effort: minimum " << min_effort.effort << ", equal split " << equal.effort << "\n";
  EXPECT_LT(min_effort.effort, equal.effort);
  EXPECT_LT(equal.eq39_deviation, 0.02);  // the split changes the internal force, not the motion
}

TEST(AugmentedObjectController, BadGainsAreRejected) {
  const ShippedMultiArm s = findShippedMultiArm("two_planar_3r");
  const MultiArmSystem sys = composeMultiArm(s.spec);
  const TaskTrajectory hold = holdTrajectory(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  AugmentedObjectGains g;
  g.squeeze = {SqueezePair{0, 2, 1.0}};
  EXPECT_THROW(AugmentedObjectController(s.spec, sys, s.task, hold, g), std::invalid_argument);
  g = AugmentedObjectGains();
  g.kp = -1;
  EXPECT_THROW(AugmentedObjectController(s.spec, sys, s.task, hold, g), std::invalid_argument);
  EXPECT_THROW(parseForceSplit("half"), std::invalid_argument);
}

}  // namespace
}  // namespace opspace::test
