// Every malformed robot description gets a ModelError naming the source, element and problem.

#include <gtest/gtest.h>

#include <opspace/model/robot_model.hpp>
#include <opspace/model/detail/urdf_outline.hpp>
#include "support/urdf_snippets.hpp"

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
  const auto model2 = RobotModel::fromUrdfString(
      robotXml(linkXml("base", "") + linkXml("l1") + linkXml("l2", "") +
               jointXml("j1", "revolute", "base", "l1") + jointXml("j2", "revolute", "l1", "l2")),
      "warn.urdf");
  ASSERT_EQ(model2.warnings().size(), 1u);
  EXPECT_NE(model2.warnings()[0].message().find("<link name=\"l2\">: moving link has no <inertial>"),
            std::string::npos)
      << model2.warnings()[0].message();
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
