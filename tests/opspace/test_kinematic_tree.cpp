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
#include "support/urdf_snippets.hpp"

#include <Eigen/Geometry>
#include <sstream>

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

// A random serial chain of n joints: revolute, continuous or prismatic at random, random unit
// axes, random joint origins and orientations, and random positive-definite inertias (principal
// moments that satisfy the triangle inequality, in a random principal frame, about an offset
// mass centre). Occasionally a fixed joint with a massive link in between (merged by the loader).
std::string randomChain(int n, RandomConfigurations& rnd) {
  auto num = [](double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  };
  auto triple = [&](double lo, double hi) { return num(rnd.uniform(lo, hi)) + " " + num(rnd.uniform(lo, hi)) + " " + num(rnd.uniform(lo, hi)); };
  auto inertia = [&]() {
    const double a = rnd.uniform(0.01, 0.1), b = rnd.uniform(0.01, 0.1), c = rnd.uniform(std::abs(a - b) + 1e-3, a + b - 1e-3);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(rnd.uniform(-3, 3), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(rnd.uniform(-3, 3), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(rnd.uniform(-3, 3), Eigen::Vector3d::UnitX())).toRotationMatrix();
    const Eigen::Matrix3d I = R * Eigen::Vector3d(a, b, c).asDiagonal() * R.transpose();
    return inertialXml(rnd.uniform(0.2, 3.0), triple(-0.2, 0.2), "0 0 0",
                       "ixx=\"" + num(I(0, 0)) + "\" ixy=\"" + num(I(0, 1)) + "\" ixz=\"" + num(I(0, 2)) + "\" iyy=\"" + num(I(1, 1)) +
                           "\" iyz=\"" + num(I(1, 2)) + "\" izz=\"" + num(I(2, 2)) + "\"");
  };
  std::string body = linkXml("base", "");
  std::string parent = "base";
  for (int k = 1; k <= n; ++k) {
    const double kind = rnd.uniform(0, 1);
    const std::string type = kind < 0.5 ? "revolute" : kind < 0.7 ? "continuous" : "prismatic";
    Eigen::Vector3d axis(rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-1, 1));
    axis.normalize();
    const std::string link = "l" + std::to_string(k);
    body += linkXml(link, inertia());
    body += jointXml("j" + std::to_string(k), type, parent, link, triple(-0.3, 0.3), triple(-3, 3),
                     num(axis(0)) + " " + num(axis(1)) + " " + num(axis(2)));
    parent = link;
    if (rnd.uniform(0, 1) < 0.2) {  // a fixed joint to a massive link
      const std::string f = "f" + std::to_string(k);
      body += linkXml(f, inertia());
      body += jointXml("jf" + std::to_string(k), "fixed", parent, f, triple(-0.2, 0.2), triple(-3, 3));
      parent = f;
    }
  }
  body += linkXml("tip", "");
  body += jointXml("tip_joint", "fixed", parent, "tip", triple(-0.2, 0.2), triple(-3, 3));
  return robotXml(body, "chain");
}

// The property test of issue #10: random chains with n = 2 ... 12, every output of the tree
// against the Simbody route at random states.
TEST(KinematicTree, MatchesTheSimbodyRouteOnRandomChains) {
  RandomConfigurations rnd;
  long compared = 0;
  for (int n = 2; n <= 12; ++n) {
    for (int chain = 0; chain < 3; ++chain) {
      const std::string xml = randomChain(n, rnd);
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
