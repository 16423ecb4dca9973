// The compiled kinematic tree (toolkit/opspace/kinematic_tree, the kernel's compile stage)
// against the Simbody route on every shipped robot at seeded random configurations within the
// joint limits and random speeds: link poses, the basic Jacobian of an offset point and its
// Jdot qdot, A, g and b.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/model/random_chain.hpp>
#include <opspace/dynamics/kinematic_tree.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/matrix_compare.hpp"
#include "support/random_configurations.hpp"

#include <Eigen/Geometry>
#include <random>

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
      Eigen::MatrixXd A_crba;
      tree.massMatrixCrba(pose, A_crba);
      EXPECT_TRUE(matricesNear(A_crba, d.A, 1e-11, 1e-12)) << robot.name << " (CRBA)\n" << A_crba << "\nvs\n" << d.A;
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

// The property test of issue #10: random chains with n = 2 ... 12, every output of the tree
// against the Simbody route at random states.
TEST(KinematicTree, MatchesTheSimbodyRouteOnRandomChains) {
  RandomConfigurations rnd;
  std::mt19937 chain_rng(rnd.seed());
  long compared = 0;
  for (int n = 2; n <= 12; ++n) {
    for (int chain = 0; chain < 3; ++chain) {
      const std::string xml = randomChainUrdf(n, chain_rng);
      const RobotModel model = RobotModel::fromUrdfString(xml, "chain n=" + std::to_string(n));
      ASSERT_EQ(model.nq(), n);
      const KinematicTree tree = KinematicTree::compile(model);
      SimTK::State s = model.defaultState();
      KinematicTree::Pose pose;
      KinematicTree::Motion motion;
      Eigen::Matrix3d R_BL;
      Eigen::Vector3d p_BL;
      const int b = tree.body("tip", &R_BL, &p_BL);
      for (int trial = 0; trial < 5; ++trial) {
        const Eigen::VectorXd q = rnd.q(model), qdot = rnd.qdot(model);
        model.setState(s, q, qdot);
        tree.forwardKinematics(q, pose);
        tree.motion(pose, qdot, motion);
        OperationalPoint P;
        P.link = "tip";
        TaskKinematics tk;
        computeTaskKinematics(model, s, P, tk);
        JointSpaceDynamics d;
        computeJointSpaceDynamics(model, s, d);
        Eigen::MatrixXd J, A;
        Eigen::VectorXd g, bias;
        tree.jacobian(pose, b, p_BL, J);
        tree.massMatrix(pose, A);
        tree.gravity(pose, g);
        tree.coriolis(pose, motion, bias);
        const std::string what = "n = " + std::to_string(n) + " chain " + std::to_string(chain);
        EXPECT_TRUE(matricesNear(J, tk.J_o, 1e-11, 1e-11)) << what;
        EXPECT_TRUE(matricesNear(Eigen::VectorXd(tree.jdotQdot(pose, motion, b, p_BL)), tk.Jdot_qdot_o, 1e-10, 1e-10)) << what;
        EXPECT_TRUE(matricesNear(A, d.A, 1e-10, 1e-11)) << what;
        Eigen::MatrixXd A_crba;
        tree.massMatrixCrba(pose, A_crba);
        EXPECT_TRUE(matricesNear(A_crba, d.A, 1e-10, 1e-11)) << what << " (CRBA)";
        EXPECT_TRUE(matricesNear(g, d.g, 1e-10, 1e-10)) << what;
        EXPECT_TRUE(matricesNear(bias, d.b, 1e-10, 1e-10)) << what << "\n" << bias.transpose() << "\n" << d.b.transpose();
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 11 * 3 * 5);
}

}  // namespace
}  // namespace opspace::test
