// Task hierarchies of any depth (toolkit/control/task_hierarchy), checked with Simbody's
// forward dynamics on the 7-DOF Panda: position (3), then orientation (3), then one joint's
// posture (1) fill the 7 DOF, and each reaches its desired acceleration exactly; a fourth,
// infeasible level (a full 7-joint posture) changes nothing above it; changing any lower
// level's command leaves every higher level's acceleration untouched (round-off).

#include <limits>
#include <Simbody.h>
#include <gtest/gtest.h>

#include <opspace/control/task_hierarchy.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

struct LevelSet {
  std::vector<HierarchyLevel> levels;
  JointSpaceDynamics dyn;
  double cond = 1;
};

LevelSet makeLevels(const RobotModel& model, const SimTK::State& s, RandomConfigurations& rnd, int depth) {
  const OperationalSpaceModel osm = osmAt(model, s, pointOn("panda_link8", Eigen::Vector3d(0, 0, 0.1)));
  LevelSet out;
  out.dyn = osm.joint;
  out.cond = osm.cond_Lambda_inv;
  auto random = [&](int m) {
    Eigen::VectorXd v(m);
    for (int i = 0; i < m; ++i) v(i) = rnd.uniform(-3, 3);
    return v;
  };
  out.levels.push_back({"position", osm.task.J.topRows(3), osm.task.Jdot_qdot.head(3), random(3)});
  out.levels.push_back({"orientation", osm.task.J.bottomRows(3), osm.task.Jdot_qdot.tail(3), random(3)});
  Eigen::MatrixXd e1 = Eigen::MatrixXd::Zero(1, 7);
  e1(0, 0) = 1;
  out.levels.push_back({"joint 1", e1, Eigen::VectorXd::Zero(1), random(1)});
  if (depth > 3) out.levels.push_back({"posture", Eigen::MatrixXd::Identity(7, 7), Eigen::VectorXd::Zero(7), random(7)});
  return out;
}

std::vector<Eigen::VectorXd> taskAccelerations(const RobotModel& model, SimTK::State s, const LevelSet& setup,
                                               const Eigen::VectorXd& tau) {
  model.setJointForces(s, tau);
  model.system().realize(s, SimTK::Stage::Acceleration);
  const Eigen::VectorXd qdd = model.qddot(s);
  std::vector<Eigen::VectorXd> out;
  for (const auto& l : setup.levels) out.push_back(l.J * qdd + l.Jdot_qdot);
  return out;
}

TEST(TaskHierarchy, EveryLevelGetsItsAccelerationAndLowerLevelsNeverDisturbHigherOnes) {
  const opspace::ShippedRobot robot = findShippedRobot("panda");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  RandomConfigurations rnd;
  int checked = 0;
  for (int k = 0; k < 8; ++k) {
    // q̇ before q: a call's arguments are evaluated in no fixed order, and these are the draws gcc made.
    const Eigen::VectorXd drawn_qd = rnd.qdot(model);
    const Eigen::VectorXd drawn_q = rnd.q(model);
    const SimTK::State s = stateAt(model, drawn_q, drawn_qd);
    LevelSet three = makeLevels(model, s, rnd, 3);
    if (three.cond > 1e6) continue;
    const HierarchyResult r3 = composeHierarchy(three.dyn, three.levels);
    EXPECT_EQ(r3.rank, (std::vector<int>{3, 3, 1}));
    const auto acc3 = taskAccelerations(model, s, three, r3.tau);
    const double tol = roundoff(7, three.cond) * 10;
    for (size_t i = 0; i < 3; ++i)
      EXPECT_TRUE(matricesNear(acc3[i], three.levels[i].xddot_star, 0, tol)) << three.levels[i].name;
    // A fourth level with 7 rows has nothing left: rank 0, and the first three are unchanged.
    LevelSet four = three;
    four.levels.push_back({"posture", Eigen::MatrixXd::Identity(7, 7), Eigen::VectorXd::Zero(7),
                           Eigen::VectorXd::Constant(7, 2.0)});
    const HierarchyResult r4 = composeHierarchy(four.dyn, four.levels);
    EXPECT_EQ(r4.rank.back(), 0);
    const auto acc4 = taskAccelerations(model, s, four, r4.tau);
    for (size_t i = 0; i < 3; ++i) EXPECT_TRUE(matricesNear(acc4[i], acc3[i], 0, tol)) << four.levels[i].name;
    // A full posture (7 rows) right below the 6-D task keeps exactly one direction (7 - 6).
    LevelSet partial = three;
    partial.levels[2] = {"posture", Eigen::MatrixXd::Identity(7, 7), Eigen::VectorXd::Zero(7), Eigen::VectorXd::Constant(7, 1.0)};
    const HierarchyResult rp = composeHierarchy(partial.dyn, partial.levels);
    EXPECT_EQ(rp.rank, (std::vector<int>{3, 3, 1}));
    const auto accp = taskAccelerations(model, s, partial, rp.tau);
    for (size_t i = 0; i < 2; ++i) EXPECT_TRUE(matricesNear(accp[i], three.levels[i].xddot_star, 0, tol));
    // Changing the command of level 3 or 2 leaves the levels above it where they were.
    for (size_t changed = 1; changed < 3; ++changed) {
      LevelSet other = three;
      other.levels[changed].xddot_star += Eigen::VectorXd::Constant(other.levels[changed].xddot_star.size(), 5.0);
      const auto acc = taskAccelerations(model, s, other, composeHierarchy(other.dyn, other.levels).tau);
      for (size_t above = 0; above < changed; ++above)
        EXPECT_TRUE(matricesNear(acc[above], acc3[above], 0, tol)) << "level " << changed << " disturbed " << above;
      EXPECT_TRUE(matricesNear(acc[changed], other.levels[changed].xddot_star, 0, tol));
    }
    ++checked;
  }
  EXPECT_GE(checked, 5);
}

TEST(TaskHierarchy, BadLevelsAreRejected) {
  JointSpaceDynamics d;
  d.A = Eigen::MatrixXd::Identity(3, 3);
  d.b = d.g = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(composeHierarchy(d, {{"wrong", Eigen::MatrixXd::Identity(2, 4), Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)}}),
               std::invalid_argument);
  Eigen::VectorXd nan = Eigen::VectorXd::Zero(2);
  nan(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(composeHierarchy(d, {{"nan", Eigen::MatrixXd::Identity(2, 3), Eigen::VectorXd::Zero(2), nan}}),
               std::invalid_argument);
  d.A(2, 2) = -1;
  EXPECT_THROW(composeHierarchy(d, {}), std::invalid_argument);
}

// Damped and plain levels (used by toolkit/control/singularity_control), with Simbody's forward
// dynamics as the route: the plain inverse equals the pseudo-inverse at a regular
// configuration; a damped level below an exact one, and the joint torque N^T Gamma_0 below
// both, never change the exact level's acceleration.
TEST(TaskHierarchy, DampedLevelsAndTheFinalProjectorLeaveExactLevelsAlone) {
  const RobotModel model = RobotModel::fromUrdfFile(findShippedRobot("panda").urdf_path);
  RandomConfigurations rnd;
  int checked = 0;
  for (int k = 0; k < 10; ++k) {
    // q̇ before q: a call's arguments are evaluated in no fixed order, and these are the draws gcc made.
    const Eigen::VectorXd drawn_qd = rnd.qdot(model);
    const Eigen::VectorXd drawn_q = rnd.q(model);
    const SimTK::State s = stateAt(model, drawn_q, drawn_qd);
    LevelSet set = makeLevels(model, s, rnd, 2);
    if (set.cond > 1e6) continue;
    ++checked;
    const double tol = roundoff(7, set.cond) * 10;
    const HierarchyLevel top = set.levels[0];
    HierarchyLevel plain = top;
    plain.inverse = RegularizedInverse::exact();
    EXPECT_TRUE(matricesNear(composeHierarchy(set.dyn, {plain}).tau, composeHierarchy(set.dyn, {top}).tau, 0, tol));
    set.levels[1].inverse = RegularizedInverse::damp(0.3);
    const HierarchyResult h = composeHierarchy(set.dyn, set.levels);
    Eigen::VectorXd gamma0(model.nv());
    for (Eigen::Index i = 0; i < gamma0.size(); ++i) gamma0(i) = rnd.uniform(-20, 20);
    const auto acc = taskAccelerations(model, s, set, h.tau + h.N.transpose() * gamma0);
    EXPECT_TRUE(matricesNear(acc[0], top.xddot_star, 0, tol * (1 + gamma0.norm()))) << "exact level";
    // The damped level does not reach its command: that is what damping costs.
    const auto acc_no_gamma0 = taskAccelerations(model, s, set, h.tau);
    EXPECT_GT((acc_no_gamma0[1] - set.levels[1].xddot_star).norm(), 1e-6);
    set.levels[1].inverse.parameter = 0.0;
    EXPECT_THROW(composeHierarchy(set.dyn, set.levels), std::invalid_argument);
  }
  EXPECT_GE(checked, 5);
}

}  // namespace
}  // namespace opspace::test
