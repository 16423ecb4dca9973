// The compiled kinematic tree (toolkit/opspace/kinematic_tree, issue #10, work in progress)
// against the Simbody route on every shipped robot at seeded random configurations within the
// joint limits and random speeds: link poses, the basic Jacobian of an offset point and its
// Jdot qdot, A, g and b.

#include <Simbody.h>
#include <gtest/gtest.h>

#include "opspace/joint_space_dynamics.hpp"
#include "opspace/kinematic_tree.hpp"
#include "opspace/task_jacobian.hpp"
#include "shipped_robots.hpp"
#include "support/matrix_compare.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

TEST(KinematicTree, MatchesTheSimbodyRouteOnEveryShippedRobot) {
  RandomConfigurations rnd;
  for (const auto& robot : loadShippedRobots()) {
    const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
    const KinematicTree tree = KinematicTree::compile(model);
    ASSERT_EQ(tree.nq(), model.nq());
    SimTK::State s = model.defaultState();
    KinematicTree::Pose pose;
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = rnd.q(model), qdot = rnd.qdot(model);
      model.setState(s, q, qdot);
      tree.forwardKinematics(q, pose);
      OperationalPoint P;
      P.link = robot.tip;
      P.p_L = Eigen::Vector3d(0.03, -0.02, 0.05);
      TaskKinematics tk;
      computeTaskKinematics(model, s, P, tk);
      Eigen::Matrix3d R_BL;
      Eigen::Vector3d p_BL;
      const int b = tree.body(robot.tip, &R_BL, &p_BL);
      Eigen::MatrixXd J;
      tree.jacobian(pose, b, p_BL + R_BL * P.p_L, J);
      EXPECT_TRUE(matricesNear(J, tk.J_o, 1e-12, 1e-12)) << robot.name << "\n" << J << "\nvs\n" << tk.J_o;
      EXPECT_TRUE(matricesNear(Eigen::Vector3d(pose.p[static_cast<size_t>(b)] + pose.R[static_cast<size_t>(b)] * (p_BL + R_BL * P.p_L)), tk.p_BP,
                               1e-12, 1e-12))
          << robot.name;
      JointSpaceDynamics d;
      computeJointSpaceDynamics(model, s, d);
      Eigen::MatrixXd A;
      Eigen::VectorXd g;
      tree.massMatrix(pose, A);
      tree.gravity(pose, g);
      EXPECT_TRUE(matricesNear(A, d.A, 1e-11, 1e-12)) << robot.name << "\n" << A << "\nvs\n" << d.A;
      EXPECT_TRUE(matricesNear(g, d.g, 1e-11, 1e-11)) << robot.name << " " << g.transpose() << " vs " << d.g.transpose();
      KinematicTree::Motion motion;
      tree.motion(pose, qdot, motion);
      Eigen::VectorXd b_tree;
      tree.coriolis(pose, motion, b_tree);
      EXPECT_TRUE(matricesNear(b_tree, d.b, 1e-11, 1e-11)) << robot.name << " " << b_tree.transpose() << " vs " << d.b.transpose();
      const Eigen::Matrix<double, 6, 1> jdq = tree.jdotQdot(pose, motion, b, p_BL + R_BL * P.p_L);
      EXPECT_TRUE(matricesNear(Eigen::VectorXd(jdq), tk.Jdot_qdot_o, 1e-11, 1e-11)) << robot.name << " " << jdq.transpose() << " vs "
                                                                                     << tk.Jdot_qdot_o.transpose();
    }
  }
}

}  // namespace
}  // namespace opspace::test
