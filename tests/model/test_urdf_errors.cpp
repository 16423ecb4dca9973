// Every malformed robot description gets a ModelError naming the source, element and problem.

#include <gtest/gtest.h>

#include <opspace/model/robot_model.hpp>
#include <opspace/model/detail/urdf_outline.hpp>
#include "support/urdf_snippets.hpp"
#include "support/model_state.hpp"
#include "support/reference_dynamics.hpp"
#include <opspace/dynamics/joint_space_dynamics.hpp>

namespace opspace::test {
namespace {

// Loads `xml` under the name "bad.urdf" and checks the error names the source, the element
// and the problem.
void expectModelError(const std::string& xml, const std::string& element,
                      const std::string& problem) {
  try {
    RobotModel::fromUrdfString(xml, "bad.urdf");
    FAIL() << "no error for a description with: " << problem;
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.urdf"), std::string::npos) << what;
    EXPECT_NE(what.find(element), std::string::npos) << what;
    EXPECT_NE(what.find(problem), std::string::npos) << what;
  }
}

const std::string kBase = linkXml("base", "") + linkXml("l1");

// tinyxml2 (the outline) and urdfdom's TinyXML read a raw '&' or an unknown entity
// differently: this was a SIGSEGV (a null joint from urdfdom), and is now an error naming the
// element. Well-formed entities keep working.
TEST(UrdfErrors, NamesTheTwoParsersReadDifferentlyAreRefused) {
  const char* problem = "urdfdom reads this name differently";
  expectModelError(robotXml(kBase + jointXml("j&1", "revolute", "base", "l1")), "<joint name=\"j&1\">", problem);
  expectModelError(robotXml(kBase + jointXml("j&unknown;1", "revolute", "base", "l1")), "<joint name=", problem);
  expectModelError(robotXml(linkXml("base", "") + linkXml("l&1") + jointXml("j1", "revolute", "base", "l&1")), "", problem);
  const RobotModel ok = RobotModel::fromUrdfString(robotXml(kBase + jointXml("j&amp;1", "revolute", "base", "l1")), "ok.urdf");
  EXPECT_EQ(ok.joints().at(0).name, "j&1");
  EXPECT_EQ(ok.nq(), 1);
}

TEST(UrdfErrors, MalformedXml) {
  expectModelError("<robot name=\"r\"><link name=\"a\"></robot>", "", "malformed XML");
}

TEST(UrdfErrors, NoRobotElement) {
  expectModelError("<?xml version=\"1.0\"?><robt name=\"r\"/>", "", "no <robot>");
}

TEST(UrdfErrors, MissingParentElement) {
  expectModelError(robotXml(kBase + "<joint name=\"j1\" type=\"revolute\"><child link=\"l1\"/>"
                                    "<limit lower=\"0\" upper=\"1\"/></joint>"),
                   "<joint name=\"j1\">", "missing <parent");
}

TEST(UrdfErrors, UndefinedChildLink) {
  expectModelError(robotXml(kBase + jointXml("j1", "revolute", "base", "ghost")),
                   "<child link=\"ghost\">", "child link 'ghost' is not defined");
}

TEST(UrdfErrors, UndefinedParentLink) {
  expectModelError(robotXml(kBase + jointXml("j1", "revolute", "ghost", "l1")),
                   "<parent link=\"ghost\">", "parent link 'ghost' is not defined");
}

TEST(UrdfErrors, Cycle) {
  // base is a root of its own; l1 and l2 form a loop that nothing roots.
  expectModelError(robotXml(kBase + linkXml("l2") + jointXml("ja", "revolute", "l1", "l2") +
                            jointXml("jb", "revolute", "l2", "l1")),
                   "<link name=\"l1\">", "cycle");
}

TEST(UrdfErrors, CycleWithoutRoot) {
  expectModelError(robotXml(linkXml("a") + linkXml("b") + jointXml("ja", "revolute", "a", "b") +
                            jointXml("jb", "revolute", "b", "a")),
                   "<robot", "no root link");
}

TEST(UrdfErrors, SeveralRoots) {
  expectModelError(robotXml(kBase + linkXml("stray") + jointXml("j1", "revolute", "base", "l1")),
                   "<robot", "several root links ('base', 'stray')");
}

TEST(UrdfErrors, TwoParents) {
  expectModelError(robotXml(kBase + linkXml("l2") + jointXml("j1", "revolute", "base", "l1") +
                            jointXml("j2", "revolute", "base", "l2") +
                            jointXml("j3", "revolute", "l2", "l1")),
                   "<joint name=\"j3\">", "already has parent joint 'j1'");
}

TEST(UrdfErrors, UnknownJointType) {
  expectModelError(robotXml(kBase + jointXml("j1", "spherical", "base", "l1")),
                   "<joint name=\"j1\">", "unknown joint type 'spherical'");
}

TEST(UrdfErrors, ZeroAxis) {
  expectModelError(robotXml(kBase + jointXml("j1", "revolute", "base", "l1", "0 0 0", "0 0 0",
                                             "0 0 0")),
                   "<axis>", "axis is the zero vector");
}

TEST(UrdfErrors, NegativeMass) {
  expectModelError(robotXml(linkXml("base", "") + linkXml("l1", inertialXml(-1.0)) +
                            jointXml("j1", "revolute", "base", "l1")),
                   "<mass>", "negative mass");
}

TEST(UrdfErrors, IndefiniteInertia) {
  expectModelError(
      robotXml(linkXml("base", "") +
               linkXml("l1", inertialXml(1.0, "0 0 0", "0 0 0",
                                         "ixx=\"0.01\" ixy=\"0.5\" ixz=\"0\" iyy=\"0.01\" "
                                         "iyz=\"0\" izz=\"0.01\"")) +
               jointXml("j1", "revolute", "base", "l1")),
      "<inertia>", "not positive semi-definite");
}

TEST(UrdfErrors, NegativeMoment) {
  expectModelError(
      robotXml(linkXml("base", "") +
               linkXml("l1", inertialXml(1.0, "0 0 0", "0 0 0",
                                         "ixx=\"-0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" "
                                         "iyz=\"0\" izz=\"0.01\"")) +
               jointXml("j1", "revolute", "base", "l1")),
      "<inertia>", "not positive semi-definite");
}

TEST(UrdfErrors, NonNumericAttribute) {
  expectModelError(robotXml(kBase + jointXml("j1", "revolute", "base", "l1", "0 zero 0")),
                   "<origin>", "'zero' is not a number");
}

TEST(UrdfErrors, NanAttribute) {
  expectModelError(robotXml(kBase + jointXml("j1", "revolute", "base", "l1", "0 nan 0")),
                   "<origin>", "is not finite");
}

TEST(UrdfErrors, RevoluteWithoutLimit) {
  expectModelError(robotXml(kBase + "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/>"
                                    "<child link=\"l1\"/></joint>"),
                   "<joint name=\"j1\">", "needs a <limit>");
}

TEST(UrdfErrors, InvertedLimits) {
  expectModelError(robotXml(kBase + "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/>"
                                    "<child link=\"l1\"/><limit lower=\"1\" upper=\"-1\"/></joint>"),
                   "<limit>", "lower limit is above the upper limit");
}

TEST(UrdfErrors, DuplicateLink) {
  expectModelError(robotXml(kBase + linkXml("l1")), "<link name=\"l1\">", "duplicate link name");
}

TEST(UrdfErrors, MimicOfUnknownJoint) {
  expectModelError(robotXml(kBase + jointXml("j1", "revolute", "base", "l1", "0 0 0", "0 0 0",
                                             "0 0 1", "<mimic joint=\"nope\"/>")),
                   "<mimic>", "mimics unknown joint 'nope'");
}

TEST(UrdfErrors, MissingFile) {
  try {
    RobotModel::fromUrdfFile("/nonexistent/robot.urdf");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf: cannot open"), std::string::npos)
        << e.what();
  }
}

// A file that never ends (a device) or is far too large for a robot description is refused
// after 256 MiB instead of being read until memory runs out.
TEST(UrdfErrors, AFileThatNeverEndsIsRefused) {
  try {
    RobotModel::fromUrdfFile("/dev/zero");
    FAIL() << "no error for /dev/zero";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/zero"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("larger than 256 MiB"), std::string::npos) << e.what();
  }
}

TEST(UrdfErrors, ErrorsCarryTheLineNumber) {
  const std::string xml = robotXml(kBase + jointXml("j1", "revolute", "base", "l1", "0 0 0",
                                                    "0 0 0", "0 0 0"));
  try {
    RobotModel::fromUrdfString(xml, "bad.urdf");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(e.line(), 5) << e.what();  // the <joint> line: header, <robot>, base, l1, joint
    EXPECT_EQ(e.source(), "bad.urdf");
  }
}

// Warnings, not errors.
TEST(UrdfWarnings, MasslessMovingLink) {
  const auto model = RobotModel::fromUrdfString(
      robotXml(linkXml("base", "") + linkXml("l1") + linkXml("l2", "") +
               jointXml("j1", "revolute", "base", "l1") + jointXml("j2", "fixed", "l1", "l2")),
      "warn.urdf");
  // l2 is fixed to l1: a massless flange is normal and not reported.
  EXPECT_TRUE(model.warnings().empty());
  // l2 moves on its own joint and carries nothing, but l3 beyond it has mass: a warning.
  const auto model2 = RobotModel::fromUrdfString(
      robotXml(linkXml("base", "") + linkXml("l1") + linkXml("l2", "") + linkXml("l3") +
               jointXml("j1", "revolute", "base", "l1") + jointXml("j2", "revolute", "l1", "l2") +
               jointXml("j3", "revolute", "l2", "l3", "0 0 0.3", "0 0 0", "0 1 0")),
      "warn.urdf");
  ASSERT_EQ(model2.warnings().size(), 1u);
  EXPECT_NE(model2.warnings()[0].message().find("<link name=\"l2\">: moving link has no <inertial>"),
            std::string::npos)
      << model2.warnings()[0].message();
}

// The mass of a link often sits in a child welded to it (a base's inertia, a sensor's housing):
// no "no <inertial>" warning then. Before, every such link was reported as massless.
TEST(UrdfWarnings, NoMissingInertialWarningWhenAWeldedChildCarriesTheMass) {
  const auto welded = RobotModel::fromUrdfString(
      robotXml(linkXml("base", "") + linkXml("l1", "") + linkXml("l1_inertia", inertialXml(2.0, "0 0 0.2")) +
               jointXml("j1", "revolute", "base", "l1") + jointXml("w", "fixed", "l1", "l1_inertia")),
      "welded.urdf");
  EXPECT_TRUE(welded.warnings().empty()) << welded.warnings()[0].message();
  EXPECT_EQ(welded.nq(), 1);
  // Welded two levels down still counts; a massless welded child does not.
  const auto deep = RobotModel::fromUrdfString(
      robotXml(linkXml("base", "") + linkXml("l1", "") + linkXml("mid", "") + linkXml("leaf", inertialXml(1.0, "0 0.1 0")) +
               linkXml("l2") + jointXml("j1", "revolute", "base", "l1") + jointXml("w1", "fixed", "l1", "mid") +
               jointXml("w2", "fixed", "mid", "leaf") + jointXml("j2", "revolute", "l1", "l2", "0 0 0.3", "0 0 0", "0 1 0")),
      "deep.urdf");
  EXPECT_TRUE(deep.warnings().empty());
  const auto empty = RobotModel::fromUrdfString(
      robotXml(linkXml("base", "") + linkXml("l1", "") + linkXml("flange", "") + linkXml("l2") +
               jointXml("j1", "revolute", "base", "l1") + jointXml("w", "fixed", "l1", "flange") +
               jointXml("j2", "revolute", "l1", "l2", "0 0 0.3", "0 0 0", "0 1 0")),
      "empty.urdf");
  ASSERT_EQ(empty.warnings().size(), 1u);
  EXPECT_NE(empty.warnings()[0].message().find("<link name=\"l1\">: moving link has no <inertial>"), std::string::npos);
}

// A movable joint that carries only massless links makes A singular at every configuration.
// It used to load, and every computation then failed with exit 1 ("A is not positive
// definite"), naming neither the file nor the joint; it is now bad input at the joint's line.
TEST(UrdfErrors, AJointThatMovesOnlyMasslessLinks) {
  expectModelError(robotXml(kBase + linkXml("l2", "") + linkXml("tool", "") + jointXml("j1", "revolute", "base", "l1") +
                            jointXml("j2", "revolute", "l1", "l2") + jointXml("t", "fixed", "l2", "tool")),
                   "<joint name=\"j2\">", "joint 'j2' moves only massless links ('l2', 'tool')");
  expectModelError(robotXml(linkXml("base", "") + linkXml("l1", inertialXml(0.0, "0 0 0", "0 0 0",
                                                                          "ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"")) +
                            jointXml("j1", "prismatic", "base", "l1")),
                   "<joint name=\"j1\">", "the joint-space inertia A is singular at every configuration");
  // A massless link followed by one with mass is fine (a warning, checked above), and so is a
  // mimic joint: it has no coordinate of its own.
  const auto mimic = RobotModel::fromUrdfString(
      robotXml(kBase + linkXml("finger", "") + jointXml("j1", "revolute", "base", "l1") +
               jointXml("jf", "revolute", "l1", "finger", "0 0 0.1", "0 0 0", "0 0 1", "<mimic joint=\"j1\"/>")),
      "mimic.urdf");
  EXPECT_EQ(mimic.nq(), 1);
  // A driver joint that moves only a massless link, while the fingers that mimic it carry mass:
  // the driver's coordinate moves mass, so A is regular and the description loads.
  const auto driver = RobotModel::fromUrdfString(
      robotXml(kBase + linkXml("driver", "") + linkXml("finger") + jointXml("j1", "revolute", "base", "l1") +
               jointXml("jd", "revolute", "l1", "driver", "0 0 0.1") +
               jointXml("jf", "prismatic", "l1", "finger", "0 0.1 0.1", "0 0 0", "0 1 0", "<mimic joint=\"jd\"/>")),
      "driver.urdf");
  EXPECT_EQ(driver.nq(), 2);
}

// Huge but finite numbers: beyond the physical scale the loader accepts (docs/reliability.md),
// each is bad input naming the element. Before: a raw Simbody exception (an axis of 1e308,
// whose norm overflows to NaN), "A is not positive definite" (a joint origin of 1e300), or a
// model that loaded and gave digits-free results (a COM offset of 5e6 m, an inertia of 1e308).
TEST(UrdfErrors, NumbersBeyondThePhysicalScale) {
  const std::string scale = "is beyond the physical scale opspace accepts";
  expectModelError(robotXml(kBase + jointXml("j1", "revolute", "base", "l1", "0 0 0", "0 0 0", "1e308 1e308 0")),
                   "<axis>", "axis component 1e+308 " + scale);
  expectModelError(robotXml(kBase + jointXml("j1", "revolute", "base", "l1", "1e300 0 0")),
                   "<origin>", "joint origin offset 1e+300 " + scale + " (|value| <= 10000 m)");
  expectModelError(robotXml(linkXml("base", "") + linkXml("l1", inertialXml(1.0, "5e6 0 0")) + jointXml("j1", "revolute", "base", "l1")),
                   "<origin>", "centre of mass offset 5e+06 " + scale);
  expectModelError(robotXml(linkXml("base", "") + linkXml("l1", inertialXml(1e13)) + jointXml("j1", "revolute", "base", "l1")),
                   "<mass>", "mass 1e+13 " + scale + " (|value| <= 1e+12 kg)");
  expectModelError(robotXml(linkXml("base", "") +
                            linkXml("l1", inertialXml(1.0, "0 0 0", "0 0 0",
                                                      "ixx=\"1e308\" ixy=\"0\" ixz=\"0\" iyy=\"1e308\" iyz=\"0\" izz=\"1e308\"")) +
                            jointXml("j1", "revolute", "base", "l1")),
                   "<inertia>", "inertia entry 1e+308 " + scale);
  // At the bounds themselves a body of consistent scale loads.
  const auto edge = RobotModel::fromUrdfString(
      robotXml(linkXml("base", "") +
               linkXml("l1", inertialXml(1e6, "1e4 0 0", "0 0 0",
                                         "ixx=\"1e12\" ixy=\"0\" ixz=\"0\" iyy=\"1e12\" iyz=\"0\" izz=\"1e12\"")) +
               jointXml("j1", "revolute", "base", "l1", "-1e4 0 0", "0 0 0", "0 0 1e6")),
      "edge.urdf");
  EXPECT_EQ(edge.nq(), 1);
  // Within the bounds but inconsistent: 1e12 kg at 1e4 m with central moments of 0.01 kg m^2.
  // The shift to the body origin (1e20 kg m^2) leaves nothing of the moments, and Simbody
  // refused the body with a raw exception; now it is bad input naming the link.
  expectModelError(robotXml(linkXml("base", "") + linkXml("l1", inertialXml(1e12, "1e4 0 0")) +
                            jointXml("j1", "revolute", "base", "l1")),
                   "<link name=\"l1\">", "Simbody cannot represent this body's inertia about its origin");
}

// The repair warning states its effect on A: |dA|_F / |A|_F in percent at q = 0 (moved into
// the limits), here against the reference dynamics (tests/support), which keeps the raw,
// non-physical inertia: its A minus the model's. A rotated inertial frame on the second link
// and a shoulder at its limit make the direction matter.
TEST(UrdfWarnings, InertiaRepairStatesItsEffectOnA) {
  const std::string xml = robotXml(
      linkXml("base", "") + linkXml("l1") +
      linkXml("l2", inertialXml(2.0, "0.2 0 0", "0.3 -0.4 0.7",
                                "ixx=\"0.002\" ixy=\"0\" ixz=\"0\" iyy=\"0.002\" iyz=\"0\" izz=\"0.05\"")) +
      jointXml("j1", "revolute", "base", "l1", "0 0 0", "0 0 0", "0 0 1") +
      "<joint name=\"j2\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l2\"/><origin xyz=\"0.4 0 0\"/>"
      "<axis xyz=\"0 1 0\"/><limit lower=\"0.5\" upper=\"2\" effort=\"10\" velocity=\"1\"/></joint>");
  const RobotModel model = RobotModel::fromUrdfString(xml, "repair.urdf");
  ASSERT_EQ(model.warnings().size(), 1u);
  const std::string m = model.warnings()[0].message();
  const std::string key = "this changes A by ";
  const size_t at = m.find(key);
  ASSERT_NE(at, std::string::npos) << m;
  const double stated = std::stod(m.substr(at + key.size()));
  const Eigen::Vector2d q0(0.0, 0.5);  // j2's lower limit is 0.5
  JointSpaceDynamics d;
  computeJointSpaceDynamics(model, stateAt(model, q0, Eigen::Vector2d::Zero()), d);
  const Eigen::MatrixXd raw = ReferenceDynamics(xml).massMatrix(q0);
  const double expected = 100.0 * (raw - d.A).norm() / d.A.norm();
  EXPECT_GT(expected, 0.1);
  EXPECT_NEAR(stated, expected, 0.01 * expected) << m;
}

TEST(UrdfWarnings, TriangleInequality) {
  // Central moments 0.01, 0.01, 0.03 break Ixx + Iyy >= Izz: a warning, and the model uses
  // the nearest physical tensor (0.01 + d, 0.01 + d, 0.03 - d) with d = 0.01/3.
  const auto model = RobotModel::fromUrdfString(
      robotXml(linkXml("base", "") +
               linkXml("l1", inertialXml(1.0, "0 0 0.3", "0 0 0",
                                         "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" "
                                         "iyz=\"0\" izz=\"0.03\"")) +
               jointXml("j1", "revolute", "base", "l1")),
      "tri.urdf");
  ASSERT_EQ(model.warnings().size(), 1u);
  EXPECT_NE(model.warnings()[0].message().find("triangle inequality"), std::string::npos);
  const Eigen::Matrix3d fixed = nearestPhysicalInertia(Eigen::Vector3d(0.01, 0.01, 0.03).asDiagonal());
  EXPECT_NEAR(fixed(0, 0), 0.01 + 0.01 / 3, 1e-16);
  EXPECT_NEAR(fixed(2, 2), 0.03 - 0.01 / 3, 1e-16);
  EXPECT_NEAR(fixed(0, 0) + fixed(1, 1), fixed(2, 2), 1e-16);
  const Eigen::Matrix3d ok = Eigen::Vector3d(0.02, 0.03, 0.04).asDiagonal();
  EXPECT_EQ(nearestPhysicalInertia(ok), ok);
}

TEST(UrdfErrors, LimitWithoutEffort) {
  expectModelError(robotXml(kBase + "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/>"
                                    "<child link=\"l1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\"/></joint>"),
                   "<limit>", "missing attribute 'effort'");
}

}  // namespace
}  // namespace opspace::test
