// Every shipped robot: A, b, g, J and Jdot qdot against the independent reference
// implementation, J against finite differences of the forward kinematics, Jdot qdot against
// central differences, and the reference's two mass-matrix routes against each other.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <opspace/errors.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"
#include "support/reference_dynamics.hpp"

namespace opspace::test {
namespace {

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class ShippedRobot : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    for (const auto& r : loadShippedRobots())
      if (r.name == GetParam()) robot_ = r;
    ASSERT_FALSE(robot_.name.empty());
    xml_ = readFile(robot_.urdf_path);
  }
  opspace::ShippedRobot robot_;
  std::string xml_;
};

TEST_P(ShippedRobot, LoadsWithoutWarningsAndNominalIsInsideLimits) {
  const RobotModel model = RobotModel::fromUrdfFile(robot_.urdf_path);
  for (const auto& w : model.warnings()) ADD_FAILURE() << w.message();
  ASSERT_EQ(robot_.nominal_q.size(), model.nq());
  EXPECT_TRUE((robot_.nominal_q.array() >= model.lowerLimits().array()).all());
  EXPECT_TRUE((robot_.nominal_q.array() <= model.upperLimits().array()).all());
}

TEST_P(ShippedRobot, MatchesIndependentReference) {
  const RobotModel model = RobotModel::fromUrdfFile(robot_.urdf_path);
  const ReferenceDynamics ref(xml_);
  RandomConfigurations rnd;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv());
  for (const Eigen::VectorXd& q : rnd.sweep(model, 10)) {
    const Eigen::VectorXd qd = rnd.qdot(model, 2.0);
    const SimTK::State s = stateAt(model, q, qd);
    JointSpaceDynamics jsd;
    computeJointSpaceDynamics(model, s, jsd);
    TaskKinematics tk;
    computeTaskKinematics(model, s, pointOn(robot_.tip, {0.02, -0.01, 0.05}), tk);
    SCOPED_TRACE("seed " + std::to_string(rnd.seed()));
    EXPECT_TRUE(matricesNear(jsd.A, ref.massMatrix(q), 1e-12));
    EXPECT_TRUE(matricesNear(jsd.b, ref.inverseDynamics(q, qd, zero, false), 1e-12, 1e-14));
    EXPECT_TRUE(matricesNear(jsd.g, ref.inverseDynamics(q, zero, zero, true), 1e-12, 1e-14));
    EXPECT_TRUE(matricesNear(tk.J_o, ref.jacobian(q, robot_.tip, {0.02, -0.01, 0.05}), 1e-12, 1e-15));
    EXPECT_TRUE(matricesNear(tk.Jdot_qdot_o, ref.jacobianBias(q, qd, robot_.tip, {0.02, -0.01, 0.05}),
                             1e-12, 1e-14));
  }
}

TEST_P(ShippedRobot, ReferenceMassMatrixRoutesAgree) {
  // CRBA-style energy sum vs RNEA columns A e_i: a check of the reference itself.
  const ReferenceDynamics ref(xml_);
  const RobotModel model = RobotModel::fromUrdfFile(robot_.urdf_path);
  RandomConfigurations rnd;
  const Eigen::VectorXd q = rnd.q(model), zero = Eigen::VectorXd::Zero(ref.nq());
  Eigen::MatrixXd A_rnea(ref.nq(), ref.nq());
  for (int i = 0; i < ref.nq(); ++i)
    A_rnea.col(i) = ref.inverseDynamics(q, zero, Eigen::VectorXd::Unit(ref.nq(), i), false);
  EXPECT_TRUE(matricesNear(ref.massMatrix(q), A_rnea, 1e-13));
}

TEST_P(ShippedRobot, JacobianMatchesFiniteDifferences) {
  const RobotModel model = RobotModel::fromUrdfFile(robot_.urdf_path);
  RandomConfigurations rnd;
  const Eigen::Vector3d p(0.03, 0.02, -0.04);
  const double h = 1e-6;
  for (int k = 0; k < 4; ++k) {
    const Eigen::VectorXd q = rnd.q(model);
    TaskKinematics tk;
    computeTaskKinematics(model, stateAt(model, q), pointOn(robot_.tip, p), tk);
    Eigen::MatrixXd J_fd(6, model.nv());
    for (int i = 0; i < model.nv(); ++i) {
      TaskKinematics plus, minus;
      computeTaskKinematics(model, stateAt(model, q + h * Eigen::VectorXd::Unit(model.nq(), i)),
                            pointOn(robot_.tip, p), plus);
      computeTaskKinematics(model, stateAt(model, q - h * Eigen::VectorXd::Unit(model.nq(), i)),
                            pointOn(robot_.tip, p), minus);
      J_fd.col(i).head<3>() = (plus.p_BP - minus.p_BP) / (2 * h);
      // Angular velocity: R_dot R^T is [w]x; central difference of R, then the axial vector.
      const Eigen::Matrix3d W = (plus.R_BL - minus.R_BL) / (2 * h) * tk.R_BL.transpose();
      J_fd.col(i).tail<3>() = 0.5 * Eigen::Vector3d(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1));
    }
    // Truncation h^2 and round-off eps/h: about 1e-10 relative; allow 1e-8.
    EXPECT_TRUE(matricesNear(tk.J_o, J_fd, 1e-8, 1e-9)) << "seed " << rnd.seed();
  }
}

TEST_P(ShippedRobot, JdotQdotMatchesCentralDifferences) {
  // Along q(t) = q + t qdot (qddot = 0): d/dt (J(q(t)) qdot) = Jdot qdot.
  const RobotModel model = RobotModel::fromUrdfFile(robot_.urdf_path);
  RandomConfigurations rnd;
  const Eigen::Vector3d p(0.03, 0.02, -0.04);
  const double h = 1e-6;
  for (int k = 0; k < 4; ++k) {
    const Eigen::VectorXd q = rnd.q(model), qd = rnd.qdot(model, 1.5);
    TaskKinematics tk, plus, minus;
    computeTaskKinematics(model, stateAt(model, q, qd), pointOn(robot_.tip, p), tk);
    computeTaskKinematics(model, stateAt(model, q + h * qd, qd), pointOn(robot_.tip, p), plus);
    computeTaskKinematics(model, stateAt(model, q - h * qd, qd), pointOn(robot_.tip, p), minus);
    const Eigen::VectorXd fd = (plus.J_o * qd - minus.J_o * qd) / (2 * h);
    EXPECT_TRUE(matricesNear(tk.Jdot_qdot_o, fd, 1e-7, 1e-8)) << "seed " << rnd.seed();
  }
}

INSTANTIATE_TEST_SUITE_P(AllShipped, ShippedRobot,
                         ::testing::Values("puma560", "stanford_arm", "panda", "planar_2r",
                                           "planar_3r"));

TEST(Puma560, Link1MassAndTransverseMomentsDoNotEnterTheDynamics) {
  // systems/tools/make_urdfs.py explains why link 1 carries m = 1 kg and Ixx = Iyy = Izz/2.
  std::string xml = readFile(systemsDirectory() + "/models/puma560.urdf");
  std::string changed = xml;
  const std::string before = "<mass value=\"1.0\"/>\n      <inertia ixx=\"0.175\" ixy=\"0\" ixz=\"0\" iyy=\"0.175\"";
  const std::string after = "<mass value=\"25.0\"/>\n      <inertia ixx=\"0.3\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\"";
  const auto at = changed.find(before);
  ASSERT_NE(at, std::string::npos);
  changed.replace(at, before.size(), after);
  const RobotModel a = RobotModel::fromUrdfString(xml, "akb");
  const RobotModel b = RobotModel::fromUrdfString(changed, "changed");
  RandomConfigurations rnd;
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd q = rnd.q(a), qd = rnd.qdot(a);
    JointSpaceDynamics ja, jb;
    computeJointSpaceDynamics(a, stateAt(a, q, qd), ja);
    computeJointSpaceDynamics(b, stateAt(b, q, qd), jb);
    EXPECT_TRUE(matricesNear(ja.A, jb.A, 1e-14));
    EXPECT_TRUE(matricesNear(ja.b, jb.b, 1e-13, 1e-15));
    EXPECT_TRUE(matricesNear(ja.g, jb.g, 1e-14, 1e-15));
  }
}


// The registries (robots.toml, macro_mini.toml, multi_arm.toml) are read by the same TOML layer
// as scenarios and study specs: a mistake is a BadInput naming the file, the line, the table and
// the key. Each registry is copied beside its models with one mistake.
class BrokenRegistry : public ::testing::Test {
 protected:
  /// A scratch folder holding the broken registry, with `models` linked to the shipped models
  /// (the URDF paths inside a registry are relative to its folder). Nothing is written into the
  /// shipped systems folder.
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("opspace_registry_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    std::filesystem::create_directory_symlink(std::filesystem::path(systemsDirectory()) / "models", dir_ / "models");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  /// `registry` from the shipped systems folder with `from` replaced by `to`.
  std::string broken(const std::string& registry, const std::string& from, const std::string& to) {
    std::string text = readFile(systemsDirectory() + "/" + registry);
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    const std::string path = (dir_ / registry).string();
    std::ofstream(path) << text;
    return path;
  }
  /// The message of the BadInput `f` throws (a failure when it throws nothing or something else).
  template <class F>
  static std::string message(F f) {
    try {
      f();
    } catch (const BadInput& e) {
      return e.what();
    }
    ADD_FAILURE() << "no BadInput";
    return "";
  }
  static int lineOf(const std::string& path, const std::string& needle) {
    std::ifstream in(path);
    std::string line;
    for (int k = 1; std::getline(in, line); ++k)
      if (line.find(needle) != std::string::npos) return k;
    return 0;
  }
  std::filesystem::path dir_;
};

TEST_F(BrokenRegistry, RobotsNameFileLineTableAndKey) {
  const std::string p = broken("robots.toml", "nominal_q = [0.3, -0.6", "nominal_q = [0.3, \"x\"");
  const std::string m = message([&] { loadShippedRobots(p); });
  EXPECT_NE(m.find(p + ":" + std::to_string(lineOf(p, "\"x\"")) + ": [puma560] nominal_q: entry 2 is not a number"),
            std::string::npos) << m;
  const std::string typo = broken("robots.toml", "tip = \"link6\"", "tipp = \"link6\"");
  const std::string u = message([&] { loadShippedRobots(typo); });
  EXPECT_NE(u.find(":" + std::to_string(lineOf(typo, "tipp")) + ": [puma560] tipp: unknown key"), std::string::npos) << u;
}

TEST_F(BrokenRegistry, MacroMiniAndMultiArmNameFileLineTableAndKey) {
  const std::string mm = broken("macro_mini.toml", "mount_link = ", "mount_lnk = ");
  const std::string a = message([&] { loadShippedMacroMini(mm); });
  EXPECT_NE(a.find(mm + ":" + std::to_string(lineOf(mm, "mount_lnk"))), std::string::npos) << a;
  EXPECT_NE(a.find("mount_lnk: unknown key"), std::string::npos) << a;
  const std::string ma = broken("multi_arm.toml", "object_size = [", "object_size = [1.0, ");
  const std::string b = message([&] { loadShippedMultiArm(ma); });
  EXPECT_NE(b.find(ma + ":" + std::to_string(lineOf(ma, "object_size"))), std::string::npos) << b;
  EXPECT_NE(b.find("object_size: expected 3 numbers, got 4"), std::string::npos) << b;
}

}  // namespace
}  // namespace opspace::test
