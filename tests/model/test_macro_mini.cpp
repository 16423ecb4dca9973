// Macro/mini composition (toolkit/model/macro_mini, systems/macro_mini.toml): the composed
// planar 3R-on-3R against the same system written by hand as one 6R chain (identical A and J),
// the coordinate partition, and the mini alone (base welded at the mount's pose) against the
// combined system's mini block.

#include <Simbody.h>
#include <gtest/gtest.h>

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
