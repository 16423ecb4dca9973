// The dual-arm closed chain (systems/dual_arm): two Panda arms welded to a free box. Under
// gravity and no control it falls as one mechanism. With projection (cvode-bdf through
// CVodeSetProjFn, arkode-erk post-step, simbody-rkm) the position and velocity constraint
// errors stay <= 1e-9 at every output time; without projection they grow.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <iostream>

#include <opspace/systems/dual_arm.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/sim/simulation.hpp>

namespace opspace::test {
namespace {

struct ChainRun {
  double worst_q = 0, worst_u = 0, final_q = 0;
  bool completed = false;
  std::string message;
  double object_drop = 0;
};

DualArmSystem pandaPair() {
  const opspace::ShippedRobot r = findShippedRobot("panda");
  DualArmSpec spec;
  spec.arm_urdf = r.urdf_path;
  spec.tip_link = "panda_link8";
  spec.q_arm = r.nominal_q;
  return makeDualArm(spec);
}

ChainRun runChain(const RobotModel& model, const Eigen::VectorXd& q0, IntegratorKind kind, bool project,
                  double duration) {
  SimulationOptions options;
  options.duration = duration;
  options.output_period = 0.01;
  options.integrator.kind = kind;
  options.integrator.rtol = 1e-6;
  options.integrator.atol = 1e-8;
  options.integrator.project = project;
  options.integrator.projection_accuracy = 1e-10;
  Simulation sim(model, q0, Eigen::VectorXd::Zero(model.nv()), options);
  ChainRun run;
  const double z0 = q0(q0.size() - 1);
  sim.setRecorder([&](const Sample& s) {
    model.system().realize(s.state, SimTK::Stage::Velocity);
    run.worst_q = std::max(run.worst_q, positionConstraintError(s.state));
    run.worst_u = std::max(run.worst_u, velocityConstraintError(s.state));
    run.final_q = positionConstraintError(s.state);
    run.object_drop = z0 - model.q(s.state)(q0.size() - 1);
  });
  const SimulationResult r = sim.run();
  run.completed = r.completed;
  run.message = r.message;
  return run;
}

TEST(DualArmChain, StartsClosedAndHasTwelveConstraintEquations) {
  const DualArmSystem sys = pandaPair();
  const RobotModel model = RobotModel::fromUrdfString(sys.urdf_xml, "dual panda", sys.options);
  EXPECT_EQ(model.loopWeldCount(), 2);
  EXPECT_EQ(model.nq(), 7 + 7 + 7);
  EXPECT_EQ(model.nv(), 7 + 7 + 6);
  SimTK::State s = model.defaultState();
  model.setState(s, sys.q0, Eigen::VectorXd::Zero(model.nv()));
  model.system().realize(s, SimTK::Stage::Position);
  EXPECT_EQ(s.getNQErr(), 12 + 1);  // two welds, and the object quaternion's unit norm
  EXPECT_LT(positionConstraintError(s), 1e-12);
}

TEST(DualArmChain, RoughStartIsAssembled) {
  const DualArmSystem sys = pandaPair();
  const RobotModel model = RobotModel::fromUrdfString(sys.urdf_xml, "dual panda", sys.options);
  Eigen::VectorXd q = sys.q0;
  q.segment(7, 7) += Eigen::VectorXd::Constant(7, 0.05);  // the right arm off by 0.05 rad per joint
  SimulationOptions options;
  options.duration = 0.01;
  Simulation sim(model, q, Eigen::VectorXd::Zero(model.nv()), options);
  model.system().realize(sim.initialState(), SimTK::Stage::Position);
  EXPECT_LT(positionConstraintError(sim.initialState()), 1e-11);
}

TEST(DualArmChain, ProjectionHoldsTheConstraintsAndWithoutItTheyDrift) {
  const DualArmSystem sys = pandaPair();
  const RobotModel model = RobotModel::fromUrdfString(sys.urdf_xml, "dual panda", sys.options);
  for (IntegratorKind kind : {IntegratorKind::CvodeBdf, IntegratorKind::ArkodeErk, IntegratorKind::SimbodyRkm}) {
    const ChainRun with = runChain(model, sys.q0, kind, true, 1.0);
    ASSERT_TRUE(with.completed) << toString(kind) << ": " << with.message;
    std::cout << "[ " << toString(kind) << " with projection: max |q err| " << with.worst_q << ", max |u err| "
              << with.worst_u << ", object dropped " << with.object_drop << " m ]\n";
    EXPECT_LE(with.worst_q, 1e-9) << toString(kind);
    EXPECT_LE(with.worst_u, 1e-9) << toString(kind);
    EXPECT_GT(with.object_drop, 0.01) << "the chain must actually move";
  }
  for (IntegratorKind kind : {IntegratorKind::CvodeBdf, IntegratorKind::ArkodeErk, IntegratorKind::CvodeAdams}) {
    const ChainRun without = runChain(model, sys.q0, kind, false, 1.0);
    ASSERT_TRUE(without.completed) << toString(kind) << ": " << without.message;
    std::cout << "[ " << toString(kind) << " without projection: max |q err| " << without.worst_q << ", max |u err| "
              << without.worst_u << " ]\n";
    EXPECT_GT(without.worst_q, 1e-8) << toString(kind) << ": drift expected without projection";
  }
}

}  // namespace
}  // namespace opspace::test
