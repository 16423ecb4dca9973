// Macro/mini composition (toolkit/model/macro_mini, systems/macro_mini.toml): the composed
// planar 3R-on-3R against the same system written by hand as one 6R chain (identical A and J),
// the coordinate partition, and the mini alone (base welded at the mount's pose) against the
// combined system's mini block.

#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <Simbody.h>
#include <gtest/gtest.h>

#include <opspace/errors.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/model/detail/urdf_compose.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

TEST(MacroMini, ComposedPlanarSystemEqualsTheSameChainWrittenAsOneUrdf) {
  const MacroMiniModel mm = loadMacroMini(findShippedMacroMini("planar_3r_on_3r"));
  const RobotModel chain = RobotModel::fromUrdfFile(std::string(OPSPACE_TEST_DATA) + "/planar_3r_on_3r.urdf");
  ASSERT_EQ(mm.model->nq(), chain.nq());
  EXPECT_EQ(mm.partition.macro, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(mm.partition.mini, (std::vector<int>{3, 4, 5}));
  RandomConfigurations rnd;
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = rnd.q(chain), qd = rnd.qdot(chain);
    const OperationalSpaceModel a = osmAt(*mm.model, stateAt(*mm.model, q, qd), mm.shipped.operationalPoint());
    const OperationalSpaceModel b = osmAt(chain, stateAt(chain, q, qd), pointOn("tip", Eigen::Vector3d::Zero(), TaskSelection::planar()));
    EXPECT_TRUE(matricesNear(a.joint.A, b.joint.A, 1e-13, 1e-13));
    EXPECT_TRUE(matricesNear(a.joint.b, b.joint.b, 1e-12, 1e-12));
    EXPECT_TRUE(matricesNear(a.task.J, b.task.J, 1e-13, 1e-13));
    EXPECT_TRUE(matricesNear(a.task.Jdot_qdot, b.task.Jdot_qdot, 1e-12, 1e-12));
  }
}

TEST(MacroMini, MiniAloneAtTheMountPoseIsTheCombinedSystemsMiniBlock) {
  for (const auto& shipped : loadShippedMacroMini()) {
    const MacroMiniModel mm = loadMacroMini(shipped);
    RandomConfigurations rnd;
    for (int k = 0; k < 5; ++k) {
      const Eigen::VectorXd q = rnd.q(*mm.model);
      const SimTK::State s = stateAt(*mm.model, q);
      const MiniAlone alone = miniAloneAt(mm, q);
      const OperationalSpaceModel full = osmAt(*mm.model, s, shipped.operationalPoint());
      const OperationalSpaceModel mini = osmAt(alone.model, stateAt(alone.model, alone.q), shipped.miniPoint());
      const Eigen::VectorXd& q_mini = alone.q;
      Eigen::MatrixXd A_mm(q_mini.size(), q_mini.size()), J_m(full.task.J.rows(), q_mini.size());
      for (Eigen::Index i = 0; i < q_mini.size(); ++i) {
        J_m.col(i) = full.task.J.col(mm.partition.mini[static_cast<size_t>(i)]);
        for (Eigen::Index j = 0; j < q_mini.size(); ++j)
          A_mm(i, j) = full.joint.A(mm.partition.mini[static_cast<size_t>(i)], mm.partition.mini[static_cast<size_t>(j)]);
      }
      EXPECT_TRUE(matricesNear(mini.joint.A, A_mm, 1e-12, 1e-12)) << shipped.name;
      EXPECT_TRUE(matricesNear(mini.task.J, J_m, 1e-12, 1e-12)) << shipped.name;
    }
  }
}

TEST(MacroMini, BadSpecsAreRejectedWithTheirSource) {
  MacroMiniSpec spec = findShippedMacroMini("planar_3r_on_3r").spec;
  spec.mount_link = "hand";
  try {
    composeMacroMini(spec);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no link 'hand' to mount the mini on"), std::string::npos) << e.what();
  }
  spec = findShippedMacroMini("planar_3r_on_3r").spec;
  spec.mini_urdf_xml = "<robot name='x'><link name='a'/><link name='b'/></robot>";
  spec.mini_source = "two_roots.urdf";
  try {
    composeMacroMini(spec);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("two_roots.urdf: more than one root link"), std::string::npos) << e.what();
  }
  spec = findShippedMacroMini("planar_3r_on_3r").spec;
  spec.mount_R(0, 0) = 2.0;
  EXPECT_THROW(composeMacroMini(spec), std::invalid_argument);
  EXPECT_THROW(findShippedMacroMini("nope"), std::invalid_argument);
  // A combined model whose coordinates are not all prefixed is not a macro/mini system.
  const RobotModel plain = RobotModel::fromUrdfFile(std::string(OPSPACE_TEST_DATA) + "/planar_3r_on_3r.urdf");
  EXPECT_THROW(partitionCoordinates(plain), std::invalid_argument);
}

// One file split at the mini's first joint (splitMacroMini, `opspace theorem2 --urdf`): the two
// parts composed again are the file loaded whole, at random states (b and Jdot qdot too); a
// split whose mini lost its first joint's origin is not.
TEST(SplitMacroMini, ThePartsComposedAgainAreTheFileWhole) {
  const std::string path = std::string(OPSPACE_TEST_DATA) + "/planar_3r_on_3r.urdf";
  const MacroMiniSpec spec = splitMacroMini(readUrdfFile(path), "joint4", path);
  EXPECT_EQ(spec.mount_link, "link3");
  const RobotModel composed = RobotModel::fromUrdfString(composeMacroMini(spec).urdf_xml, "split");
  const RobotModel whole = RobotModel::fromUrdfFile(path);
  ASSERT_EQ(composed.nq(), 6);
  const CoordinatePartition part = partitionCoordinates(composed);
  EXPECT_EQ(part.macro, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(part.mini, (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(composed.coordinateNames()[3], "mini/joint4");
  // The mutation: the mini's first joint moved 1 cm along its parent's x (its <origin> lost).
  MacroMiniSpec moved = spec;
  const std::string origin = "<origin xyz=\"0.8 0 0\"";
  const size_t at = moved.mini_urdf_xml.find(origin);
  ASSERT_NE(at, std::string::npos) << moved.mini_urdf_xml;
  moved.mini_urdf_xml.replace(at, origin.size(), "<origin xyz=\"0.81 0 0\"");
  const RobotModel wrong = RobotModel::fromUrdfString(composeMacroMini(moved).urdf_xml, "moved");
  RandomConfigurations rnd;
  double worst_wrong = 0;
  for (int k = 0; k < 10; ++k) {
    const Eigen::VectorXd q = rnd.q(whole), qd = rnd.qdot(whole);
    const OperationalSpaceModel a = osmAt(composed, stateAt(composed, q, qd), pointOn("mini/tip", Eigen::Vector3d::Zero(), TaskSelection::planar()));
    const OperationalSpaceModel b = osmAt(whole, stateAt(whole, q, qd), pointOn("tip", Eigen::Vector3d::Zero(), TaskSelection::planar()));
    const OperationalSpaceModel c = osmAt(wrong, stateAt(wrong, q, qd), pointOn("mini/tip", Eigen::Vector3d::Zero(), TaskSelection::planar()));
    EXPECT_TRUE(matricesNear(a.joint.A, b.joint.A, 1e-13, 1e-13));
    EXPECT_TRUE(matricesNear(a.joint.b, b.joint.b, 1e-12, 1e-12));
    EXPECT_TRUE(matricesNear(a.task.J, b.task.J, 1e-13, 1e-13));
    EXPECT_TRUE(matricesNear(a.task.Jdot_qdot, b.task.Jdot_qdot, 1e-12, 1e-12));
    worst_wrong = std::max(worst_wrong, (c.joint.A - b.joint.A).cwiseAbs().maxCoeff() / b.joint.A.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(worst_wrong, 1e-4);
}

// checkSplit, the verifier `theorem2 --urdf` reports: the split of a user's combined file passes
// against the file loaded whole at random q, and fails on two named wrong splits (copies of the
// file loaded as the split system): the mini mounted 1 cm off its place (on this x-y base a
// constant offset that A and J cannot see: the pose residual does), and a mini link's mass
// changed (A differs, J and the pose do not).
TEST(SplitMacroMini, CheckSplitPassesTheSplitAndFailsNamedWrongOnes) {
  const std::string path = std::string(OPSPACE_TEST_DATA) + "/user_systems/xy_base_with_arm.urdf";
  const RobotModel whole = RobotModel::fromUrdfFile(path);
  auto splitOf = [](const std::string& file) {
    return loadMacroMini(macroMiniFromCombinedUrdf(file, "j1", "tip", Eigen::Vector3d::Zero(), "planar"));
  };
  const MacroMiniModel right = splitOf(path);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("opspace_split_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto edited = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string t = text;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    std::ofstream(dir / name) << t;
    return splitOf((dir / name).string());
  };
  const MacroMiniModel moved = edited("moved.urdf", "<origin xyz=\"0.1 0 0.05\"", "<origin xyz=\"0.11 0 0.05\"");
  const MacroMiniModel heavier = edited("heavier.urdf", "<mass value=\"0.8\"/>", "<mass value=\"0.9\"/>");
  RandomConfigurations rnd;
  double worst = 0, moved_min = 1e9, heavier_A_min = 1e9, heavier_J_max = 0;
  for (int k = 0; k < 10; ++k) {
    const Eigen::VectorXd q_file = rnd.q(whole);
    Eigen::VectorXd q(q_file.size());
    const std::vector<int> idx = splitCoordinateIndex(whole, *right.model);
    for (size_t i = 0; i < idx.size(); ++i) q(idx[i]) = q_file(static_cast<Eigen::Index>(i));
    const SplitCheck ok = checkSplit(whole, right, q);
    EXPECT_TRUE(ok.passed()) << ok.A << " " << ok.J << " " << ok.pose;
    worst = std::max({worst, ok.A, ok.J, ok.pose});
    const SplitCheck m = checkSplit(whole, moved, q);
    EXPECT_FALSE(m.passed());
    moved_min = std::min(moved_min, m.pose);
    const SplitCheck h = checkSplit(whole, heavier, q);
    EXPECT_FALSE(h.passed());
    heavier_A_min = std::min(heavier_A_min, h.A);
    heavier_J_max = std::max({heavier_J_max, h.J, h.pose});
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(moved_min, 0.01, 1e-9);  // the 1 cm
  EXPECT_GT(heavier_A_min, 1e-4);
  EXPECT_LT(heavier_J_max, 1e-12);  // mass does not enter J
  EXPECT_THROW(checkSplit(whole, right, Eigen::VectorXd::Zero(2)), BadInput);
  EXPECT_THROW(checkSplit(RobotModel::fromUrdfFile(std::string(OPSPACE_TEST_DATA) + "/planar_3r_on_3r.urdf"), right,
                          Eigen::VectorXd::Zero(right.model->nq())),
               BadInput);  // another file's coordinates
  std::filesystem::remove_all(dir);
}

TEST(SplitMacroMini, BadSplitsNameTheFileAndTheJoint) {
  const std::string path = std::string(OPSPACE_TEST_DATA) + "/planar_3r_on_3r.urdf";
  const std::string xml = readUrdfFile(path);
  auto message = [&](const std::string& text, const std::string& joint) -> std::string {
    try {
      const MacroMiniSpec spec = splitMacroMini(text, joint, "f.urdf");
      (void)partitionCoordinates(RobotModel::fromUrdfString(composeMacroMini(spec).urdf_xml, "f.urdf"));
    } catch (const BadInput& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message(xml, "elbow").find("f.urdf: --mini-first-joint: no joint 'elbow' (moving joints: joint1, joint2"),
            std::string::npos);
  EXPECT_NE(message(xml, "tip_joint").find("'tip_joint' is a fixed joint"), std::string::npos);
  EXPECT_NE(message(xml, "joint1").find("the macro has no coordinates"), std::string::npos) << message(xml, "joint1");
  EXPECT_NE(message("<robot", "joint1").find("f.urdf:1: malformed XML"), std::string::npos) << message("<robot", "joint1");
  std::string mimic = xml;
  const std::string j5 = "<joint name=\"joint5\" type=\"revolute\">";
  const size_t at = mimic.find(j5);
  ASSERT_NE(at, std::string::npos);
  mimic.insert(at + j5.size(), "<mimic joint=\"joint2\" multiplier=\"1\"/>");
  EXPECT_NE(message(mimic, "joint4").find("joint 'joint5' mimics 'joint2' on the other side of the split at 'joint4'"),
            std::string::npos) << message(mimic, "joint4");
}

TEST(MacroMini, RpyRoundTrip) {
  RandomConfigurations rnd;
  for (int k = 0; k < 50; ++k) {
    // Drawn last to first: the order gcc evaluated the constructor's arguments in (unspecified).
    const double yaw = rnd.uniform(-3, 3), pitch = rnd.uniform(-1.5, 1.5), roll = rnd.uniform(-3, 3);
    const Eigen::Vector3d rpy(roll, pitch, yaw);
    const Eigen::Matrix3d R = rotationFromRpy(rpy);
    EXPECT_TRUE(matricesNear(rotationFromRpy(urdfRpy(R)), R, 1e-12, 1e-12));
  }
}

}  // namespace
}  // namespace opspace::test
