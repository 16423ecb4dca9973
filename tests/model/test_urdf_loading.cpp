// URDF -> Simbody: conventions and edge cases, each checked against the independent reference
// implementation in tests/support or against a closed form.

#include <limits>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"
#include "support/reference_dynamics.hpp"
#include "support/urdf_snippets.hpp"

namespace opspace::test {
namespace {

// A, g and the Jacobian of `link` of the toolkit model against the reference, at random q.
void expectMatchesReference(const std::string& xml, const std::string& link,
                            const Eigen::Vector3d& p_L = Eigen::Vector3d::Zero(),
                            const ModelOptions& options = {}) {
  const RobotModel model = RobotModel::fromUrdfString(xml, "test", options);
  const ReferenceDynamics ref(xml, options.gravity);
  ASSERT_EQ(model.nq(), ref.nq());
  RandomConfigurations rnd;
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd q = rnd.q(model), qd = rnd.qdot(model);
    const SimTK::State s = stateAt(model, q, qd);
    JointSpaceDynamics jsd;
    computeJointSpaceDynamics(model, s, jsd);
    TaskKinematics tk;
    computeTaskKinematics(model, s, pointOn(link, p_L), tk);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv());
    // Expected zeros (a joint axis along gravity) get an absolute floor at round-off of the
    // physical scale m |g| l ~ 10 N m.
    EXPECT_TRUE(matricesNear(jsd.A, ref.massMatrix(q), 1e-13)) << "seed " << rnd.seed();
    EXPECT_TRUE(matricesNear(jsd.g, ref.inverseDynamics(q, zero, zero, true), 1e-13, 1e-13));
    EXPECT_TRUE(matricesNear(jsd.b, ref.inverseDynamics(q, qd, zero, false), 1e-13, 1e-15));
    EXPECT_TRUE(matricesNear(tk.J_o, ref.jacobian(q, link, p_L), 1e-13, 1e-15));
    EXPECT_TRUE(matricesNear(tk.Jdot_qdot_o, ref.jacobianBias(q, qd, link, p_L), 1e-13, 1e-15));
    EXPECT_TRUE(matricesNear(tk.p_BP, ref.position(q, link, p_L), 1e-14, 1e-15));
    EXPECT_TRUE(matricesNear(tk.R_BL, ref.rotation(q, link), 1e-14, 1e-15));
  }
}

TEST(UrdfLoading, SpatialArmMatchesReference) { expectMatchesReference(spatialArm3R(), "l3", {0.1, 0.2, -0.05}); }

TEST(UrdfLoading, RpyAtGimbalLock) {
  // pitch = pi/2 makes roll and yaw act about the same axis.
  const std::string xml = robotXml(
      linkXml("base", "") + linkXml("l1") + linkXml("l2") +
      jointXml("j1", "revolute", "base", "l1", "0 0 0.2", "0.3 1.5707963267948966 0.5") +
      jointXml("j2", "revolute", "l1", "l2", "0.3 0 0", "0 -1.5707963267948966 0", "1 0 0"));
  expectMatchesReference(xml, "l2", {0.1, 0, 0});
  // And the frame itself: at q = 0, R(l1) = Rz(0.5) Ry(pi/2) Rx(0.3).
  const RobotModel model = RobotModel::fromUrdfString(xml, "gimbal");
  TaskKinematics tk;
  computeTaskKinematics(model, stateAt(model, Eigen::VectorXd::Zero(2)), pointOn("l1"), tk);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_TRUE(matricesNear(tk.R_BL, R, 1e-15, 1e-15));
}

TEST(UrdfLoading, RotatedInertialFrameIsReexpressed) {
  // The same body described twice: an inertia in a rotated <inertial><origin> frame, and the
  // same tensor rotated into the link frame by hand (R I R^T), with rpy = 0.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Matrix3d I = Eigen::Vector3d(0.01, 0.03, 0.035).asDiagonal();
  const Eigen::Matrix3d IL = R * I * R.transpose();
  auto inertiaAttrs = [](const Eigen::Matrix3d& M) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "ixx=\"%.17g\" ixy=\"%.17g\" ixz=\"%.17g\" iyy=\"%.17g\" iyz=\"%.17g\" izz=\"%.17g\"",
                  M(0, 0), M(0, 1), M(0, 2), M(1, 1), M(1, 2), M(2, 2));
    return std::string(buf);
  };
  auto arm = [&](const std::string& rpy, const Eigen::Matrix3d& M) {
    return robotXml(linkXml("base", "") + linkXml("l1") +
                    linkXml("l2", inertialXml(1.3, "0.2 0.05 -0.03", rpy, inertiaAttrs(M))) +
                    jointXml("j1", "revolute", "base", "l1", "0 0 0", "0 0 0", "0 0 1") +
                    jointXml("j2", "revolute", "l1", "l2", "0.5 0 0", "0 0 0", "0 1 0"));
  };
  const RobotModel rotated = RobotModel::fromUrdfString(arm("0.2 -0.4 0.7", I), "rotated");
  const RobotModel by_hand = RobotModel::fromUrdfString(arm("0 0 0", IL), "by_hand");
  RandomConfigurations rnd;
  for (int k = 0; k < 4; ++k) {
    const Eigen::VectorXd q = rnd.q(rotated);
    JointSpaceDynamics a, b;
    computeJointSpaceDynamics(rotated, stateAt(rotated, q), a);
    computeJointSpaceDynamics(by_hand, stateAt(by_hand, q), b);
    EXPECT_TRUE(matricesNear(a.A, b.A, 1e-14));
  }
  expectMatchesReference(arm("0.2 -0.4 0.7", I), "l2");
}

TEST(UrdfLoading, FixedToolFlangeMergeAndWeldAgree) {
  const std::string xml = robotXml(
      linkXml("base", "") + linkXml("l1") + linkXml("l2") +
      linkXml("flange", inertialXml(0.4, "0 0 0.02", "0 0 0")) + linkXml("tcp", "") +
      jointXml("j1", "revolute", "base", "l1", "0 0 0.3", "0 0 0", "0 0 1") +
      jointXml("j2", "revolute", "l1", "l2", "0.4 0 0", "1.5707963267948966 0 0", "0 0 1") +
      jointXml("flange_joint", "fixed", "l2", "flange", "0.3 0 0", "0 1.5707963267948966 0") +
      jointXml("tcp_joint", "fixed", "flange", "tcp", "0 0 0.1", "0 0 0"));
  ModelOptions weld;
  weld.fixed_joints = FixedJointPolicy::Weld;
  const RobotModel merged = RobotModel::fromUrdfString(xml, "merge");
  const RobotModel welded = RobotModel::fromUrdfString(xml, "weld", weld);
  EXPECT_LT(merged.matter().getNumBodies(), welded.matter().getNumBodies());
  EXPECT_EQ(merged.linkFrame("tcp").body, merged.linkFrame("l2").body);
  RandomConfigurations rnd;
  for (int k = 0; k < 4; ++k) {
    const Eigen::VectorXd q = rnd.q(merged), qd = rnd.qdot(merged);
    const auto a = osmAt(merged, stateAt(merged, q, qd), pointOn("tcp", {0.01, 0, 0}));
    const auto b = osmAt(welded, stateAt(welded, q, qd), pointOn("tcp", {0.01, 0, 0}));
    EXPECT_TRUE(matricesNear(a.joint.A, b.joint.A, 1e-14));
    EXPECT_TRUE(matricesNear(a.joint.g, b.joint.g, 1e-14));
    EXPECT_TRUE(matricesNear(a.task.J, b.task.J, 1e-14, 1e-16));
    EXPECT_TRUE(matricesNear(a.Lambda_inv, b.Lambda_inv, 1e-13));
  }
  expectMatchesReference(xml, "tcp", {0.01, 0, 0});
  expectMatchesReference(xml, "tcp", {0.01, 0, 0}, weld);
}

TEST(UrdfLoading, NegativeAndUnnormalisedAxes) {
  expectMatchesReference(spatialArm3R("0 -1 0"), "l3");
  expectMatchesReference(spatialArm3R("0 -2.5 0"), "l3");
  expectMatchesReference(spatialArm3R("0.3 -1 0.2"), "l3");
  // The scale of an axis means nothing: "0 -2.5 0" is "0 -1 0".
  const RobotModel a = RobotModel::fromUrdfString(spatialArm3R("0 -1 0"), "a");
  const RobotModel b = RobotModel::fromUrdfString(spatialArm3R("0 -2.5 0"), "b");
  EXPECT_TRUE(matricesNear(b.joint("j2").axis, Eigen::Vector3d(0, -1, 0), 0, 1e-16));
  const Eigen::VectorXd q = Eigen::Vector3d(0.3, 0.8, -0.4);
  TaskKinematics ta, tb;
  computeTaskKinematics(a, stateAt(a, q), pointOn("l3"), ta);
  computeTaskKinematics(b, stateAt(b, q), pointOn("l3"), tb);
  EXPECT_TRUE(matricesNear(ta.J_o, tb.J_o, 1e-15, 1e-16));
}

TEST(UrdfLoading, PrismaticAndContinuousJoints) {
  const std::string xml = robotXml(
      linkXml("base", "") + linkXml("l1") + linkXml("l2") + linkXml("l3") +
      jointXml("j1", "continuous", "base", "l1", "0 0 0.1", "0.1 0 0", "0 0 1") +
      jointXml("j2", "prismatic", "l1", "l2", "0.2 0 0", "0 0.3 0", "1 1 0") +
      jointXml("j3", "revolute", "l2", "l3", "0 0.1 0", "0 0 0", "1 0 0"));
  expectMatchesReference(xml, "l3", {0.05, 0.02, 0.1});
  const RobotModel model = RobotModel::fromUrdfString(xml, "t");
  EXPECT_EQ(model.joint("j1").type, JointType::Continuous);
  EXPECT_TRUE(std::isinf(model.lowerLimits()(0)));
  EXPECT_DOUBLE_EQ(model.lowerLimits()(1), -2.0);
  EXPECT_DOUBLE_EQ(model.upperLimits()(2), 2.0);
}

TEST(UrdfLoading, CoordinatesFollowDocumentOrder) {
  // Joint names sort the other way round, and the tree is declared child-first: q order must
  // still be the order of the <joint> elements.
  const std::string xml = robotXml(
      linkXml("base", "") + linkXml("b_link") + linkXml("a_link") + linkXml("c_link") +
      jointXml("zeta", "revolute", "base", "b_link", "0 0 0", "0 0 0", "0 0 1") +
      jointXml("beta", "revolute", "a_link", "c_link", "0.3 0 0", "0 0 0", "0 1 0") +
      jointXml("alpha", "revolute", "b_link", "a_link", "0.4 0 0", "0 0 0", "1 0 0"));
  const RobotModel model = RobotModel::fromUrdfString(xml, "order");
  EXPECT_EQ(model.speedNames(), (std::vector<std::string>{"zeta", "beta", "alpha"}));
  EXPECT_EQ(model.joint("alpha").q_index, 2);
  expectMatchesReference(xml, "c_link", {0.1, 0, 0});
}

TEST(UrdfLoading, MimicJointIsCoordinateCoupler) {
  const std::string xml = robotXml(
      linkXml("base", "") + linkXml("l1") + linkXml("l2") + linkXml("l3") +
      jointXml("j1", "revolute", "base", "l1", "0 0 0", "0 0 0", "0 0 1") +
      jointXml("j2", "revolute", "l1", "l2", "0.4 0 0", "0 0 0", "0 1 0") +
      jointXml("j3", "revolute", "l2", "l3", "0.3 0 0", "0 0 0", "0 1 0",
               "<mimic joint=\"j2\" multiplier=\"-0.5\" offset=\"0.1\"/>"));
  const RobotModel model = RobotModel::fromUrdfString(xml, "mimic");
  EXPECT_TRUE(model.hasMimicJoints());
  EXPECT_EQ(model.nq(), 2);
  EXPECT_EQ(model.nqSimbody(), 3);
  EXPECT_EQ(model.matter().getNumConstraints(), 1);
  const SimTK::State s = stateAt(model, Eigen::Vector2d(0.3, 0.6), Eigen::Vector2d(0.2, -0.4));
  EXPECT_NEAR(s.getQ()[2], -0.5 * 0.6 + 0.1, 1e-15);  // coordinate index of j3 in Simbody
  EXPECT_NEAR(s.getU()[2], -0.5 * -0.4, 1e-15);
  // Simbody's own constraint error is zero at the state we set.
  EXPECT_LT(std::abs(s.getQErr()[0]), 1e-15);
  expectMatchesReference(xml, "l3", {0.2, 0, 0});
}

// A <mimic> left on a fixed joint (seen in a published humanoid's arm): a warning naming it, and
// the model is the one without the tag (same A at random states, the reference dynamics too).
TEST(UrdfLoading, MimicOnAFixedJointIsWarnedAboutAndIgnored) {
  const std::string joints = jointXml("j1", "revolute", "base", "l1", "0 0 0", "0 0 0", "0 0 1") +
                             jointXml("j2", "revolute", "l1", "l2", "0.4 0 0", "0 0 0", "0 1 0");
  const std::string plain = robotXml(linkXml("base", "") + linkXml("l1") + linkXml("l2") + linkXml("l3") + joints +
                                     jointXml("f", "fixed", "l2", "l3", "0.3 0 0", "0 0 0", "0 0 1"));
  const std::string tagged = robotXml(linkXml("base", "") + linkXml("l1") + linkXml("l2") + linkXml("l3") + joints +
                                      jointXml("f", "fixed", "l2", "l3", "0.3 0 0", "0 0 0", "0 0 1",
                                               "<mimic joint=\"j2\" multiplier=\"2\"/>"));
  const RobotModel a = RobotModel::fromUrdfString(plain, "plain"), b = RobotModel::fromUrdfString(tagged, "tagged");
  EXPECT_TRUE(a.warnings().empty());
  ASSERT_EQ(b.warnings().size(), 1u);
  EXPECT_NE(b.warnings()[0].message().find("<mimic> on fixed joint 'f' is ignored"), std::string::npos) << b.warnings()[0].message();
  EXPECT_FALSE(b.hasMimicJoints());
  EXPECT_EQ(b.nq(), 2);
  RandomConfigurations rnd;
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd q = rnd.q(a), qd = rnd.qdot(a);
    JointSpaceDynamics da, db;
    computeJointSpaceDynamics(a, stateAt(a, q, qd), da);
    computeJointSpaceDynamics(b, stateAt(b, q, qd), db);
    EXPECT_TRUE(matricesNear(db.A, da.A, 1e-15, 1e-15));
    EXPECT_TRUE(matricesNear(db.b, da.b, 1e-15, 1e-15));
  }
  expectMatchesReference(tagged, "l3", {0.1, 0, 0});
}

// setState and normalizedQ use a floating joint's quaternion divided by its norm.
TEST(UrdfLoading, NormalizedQDividesTheQuaternionByItsNorm) {
  const std::string xml = robotXml(linkXml("world", "") + linkXml("body") +
                                   "<joint name=\"free\" type=\"floating\"><parent link=\"world\"/><child link=\"body\"/></joint>");
  const RobotModel model = RobotModel::fromUrdfString(xml, "free");
  ASSERT_EQ(model.nq(), 7);
  Eigen::VectorXd q(7);
  q << 2, 0, 0, 0, 0.1, 0.2, 0.3;
  const Eigen::VectorXd u = model.normalizedQ(q);
  EXPECT_DOUBLE_EQ(u(0), 1.0);
  EXPECT_DOUBLE_EQ(u(4), 0.1);
  EXPECT_TRUE(matricesNear(model.q(stateAt(model, q, Eigen::VectorXd::Zero(6))), u, 1e-15, 1e-15));
  q.head<4>().setZero();
  EXPECT_THROW(model.normalizedQ(q), std::invalid_argument);
}

TEST(UrdfLoading, FloatingBodyHasClosedFormTaskInertia) {
  // A free rigid body: at its mass centre, Lambda_o is the spatial inertia diag(m I, I_G).
  const std::string xml = robotXml(
      linkXml("world", "") +
      linkXml("body", inertialXml(2.5, "0 0 0", "0 0 0",
                                  "ixx=\"0.1\" ixy=\"0.01\" ixz=\"0\" iyy=\"0.2\" iyz=\"0.02\" izz=\"0.25\"")) +
      jointXml("free", "floating", "world", "body", "0 0 1", "0 0 0"));
  const RobotModel model = RobotModel::fromUrdfString(xml, "free");
  ASSERT_EQ(model.nq(), 7);
  ASSERT_EQ(model.nv(), 6);
  Eigen::VectorXd q(7);
  const Eigen::Quaterniond quat(Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 3).normalized()));
  q << quat.w(), quat.x(), quat.y(), quat.z(), 0.3, -0.2, 0.5;
  const auto osm = osmAt(model, stateAt(model, q), pointOn("body"));
  ASSERT_FALSE(osm.singular);
  Eigen::Matrix3d I_B;
  I_B << 0.1, 0.01, 0, 0.01, 0.2, 0.02, 0, 0.02, 0.25;
  const Eigen::Matrix3d R = quat.toRotationMatrix();
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(6, 6);
  expected.topLeftCorner<3, 3>() = 2.5 * Eigen::Matrix3d::Identity();
  expected.bottomRightCorner<3, 3>() = R * I_B * R.transpose();
  EXPECT_TRUE(matricesNear(*osm.Lambda, expected, 1e-14, 1e-15));
  // Gravity: p = -m g on the force rows, zero moment (eq. 24).
  Eigen::VectorXd p_expected = Eigen::VectorXd::Zero(6);
  p_expected(2) = 2.5 * 9.81;
  EXPECT_TRUE(matricesNear(*osm.p, p_expected, 1e-14, 1e-14));
  EXPECT_TRUE(matricesNear(osm.task.p_BP, Eigen::Vector3d(0.3, -0.2, 1.5), 1e-15, 1e-15));
}

TEST(UrdfLoading, GravityIsConfigurable) {
  ModelOptions options;
  options.gravity = Eigen::Vector3d(1.0, -2.0, 3.0);
  expectMatchesReference(spatialArm3R(), "l3", Eigen::Vector3d::Zero(), options);
  options.gravity = Eigen::Vector3d::Zero();
  const RobotModel model = RobotModel::fromUrdfString(spatialArm3R(), "nog", options);
  JointSpaceDynamics jsd;
  computeJointSpaceDynamics(model, stateAt(model, Eigen::Vector3d(0.2, 0.4, 0.6)), jsd);
  EXPECT_EQ(jsd.g.cwiseAbs().maxCoeff(), 0.0);
}

TEST(UrdfLoading, PlanarJointLoads) {
  const std::string xml = robotXml(linkXml("world", "") + linkXml("puck") +
                                   jointXml("slide", "planar", "world", "puck", "0 0 0", "0 0 0", "0 0 1"));
  const RobotModel model = RobotModel::fromUrdfString(xml, "planar");
  EXPECT_EQ(model.nq(), 3);
  EXPECT_EQ(model.speedNames()[1], "slide/x");
}

// A planar joint's x and y coordinates translate along the joint frame's own x and y (axis z),
// including a joint frame turned about z, and a joint about x slides in the frame's y-z plane.
TEST(UrdfLoading, PlanarJointCoordinatesAreTheJointFramesAxes) {
  struct Case {
    const char* rpy;
    const char* axis;
    Eigen::Vector3d along_x, along_y;  // world directions of the x and y coordinates
  };
  for (const Case& c : {Case{"0 0 0", "0 0 1", Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()},
                        Case{"0 0 1.5707963267948966", "0 0 1", Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitX()},
                        Case{"0 0 0", "1 0 0", Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()}}) {
    const std::string xml = robotXml(linkXml("world", "") + linkXml("puck") +
                                     jointXml("slide", "planar", "world", "puck", "0.1 0.2 0.3", c.rpy, c.axis));
    const RobotModel model = RobotModel::fromUrdfString(xml, "planar");
    const Eigen::Vector3d origin(0.1, 0.2, 0.3);
    for (int k = 1; k <= 2; ++k) {
      Eigen::Vector3d q = Eigen::Vector3d::Zero();
      q(k) = 0.25;
      const auto osm = osmAt(model, stateAt(model, q), pointOn("puck"));
      const Eigen::Vector3d expected = origin + 0.25 * (k == 1 ? c.along_x : c.along_y);
      EXPECT_TRUE(matricesNear(osm.task.p_BP, expected, 1e-14, 1e-14)) << c.rpy << " axis " << c.axis << " coordinate " << k << ": "
                                                                        << osm.task.p_BP.transpose();
    }
  }
}

TEST(UrdfLoading, RosStyleDescriptionMatchesReference) {
  // Visuals, meshes, materials, transmissions, gazebo tags, a world link and fixed chains.
  std::ifstream in(std::string(OPSPACE_TEST_DATA) + "/ros_style_arm.urdf");
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(xml.empty());
  const RobotModel model = RobotModel::fromUrdfString(xml, "ros_style_arm.urdf");
  EXPECT_TRUE(model.warnings().empty());
  EXPECT_EQ(model.speedNames(), (std::vector<std::string>{"shoulder_pan_joint", "shoulder_lift_joint",
                                                          "elbow_joint", "wrist_joint"}));
  expectMatchesReference(xml, "tool0", {0.0, 0.0, 0.02});
}

TEST(UrdfLoading, StateSizeAndFiniteChecks) {
  const RobotModel model = RobotModel::fromUrdfString(spatialArm3R(), "arm");
  SimTK::State s = model.defaultState();
  EXPECT_THROW(model.setState(s, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(model.setState(s, Eigen::Vector3d(0, std::numeric_limits<double>::quiet_NaN(), 0), Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(model.linkFrame("nope"), std::invalid_argument);
}

}  // namespace
}  // namespace opspace::test
