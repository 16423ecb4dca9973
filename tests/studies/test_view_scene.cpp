// The viewer's scenes (studies/opspace/studies/view, docs/viewer.md) against independent routes:
// link poses against the kernel's own recursion for the operational point, every drawn
// ellipsoid axis against Simbody's operators (u^T J_v A^-1 J_v^T u = 1/m), D_s against the
// singularity factors, meshes and their fallback, and the bad inputs. The pixels are checked
// in a real browser by tests/viewer/test_viewer_browser.py.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include <opspace/compute.hpp>
#include <opspace/data.hpp>
#include <opspace/errors.hpp>
#include <opspace/model.hpp>
#include <opspace/studies/view/scene.hpp>
#include <opspace/analysis/augmented_object.hpp>
#include <opspace/analysis/inertia_ellipsoid.hpp>
#include <opspace/model/macro_mini.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/systems/shipped_singularities.hpp>

#include "support/random_configurations.hpp"

namespace opspace {
namespace {
namespace fs = std::filesystem;
using studies::RobotScene;
using studies::SceneEllipsoid;
using studies::SceneOptions;

std::shared_ptr<const RobotModel> shipped(const std::string& name) {
  return std::make_shared<const RobotModel>(RobotModel::fromUrdfFile(findShippedRobot(name).urdf_path));
}

OperationalPoint pointOf(const std::string& name) {
  const ShippedRobot r = findShippedRobot(name);
  OperationalPoint p;
  p.link = r.tip;
  p.p_L = r.point;
  p.task = TaskSelection::parse(r.task);
  return p;
}

Eigen::Vector3d v3(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

/// The largest relative residual of an ellipsoid against an effective-mass inverse block B
/// (in base axes): for each axis u_k of mass m_k, |m_k u_k^T B u_k - 1|, and the axes'
/// orthonormality. An infinite mass must have u^T B u ~ 0.
double ellipsoidResidual(const nlohmann::json& e, const Eigen::Matrix3d& B) {
  double worst = 0;
  Eigen::Matrix3d U;
  for (int k = 0; k < 3; ++k) {
    U.col(k) = v3(e["axes"][k]);
    const double quad = U.col(k).dot(B * U.col(k));
    if (e["infinite"][k].get<bool>() || (e["values"][k].is_number() && e["values"][k].get<double>() == 0.0))
      worst = std::max(worst, std::abs(quad) / B.norm());  // infinite mass, or an axis outside a planar task
    else
      worst = std::max(worst, std::abs(e["values"][k].get<double>() * quad - 1.0));
  }
  worst = std::max(worst, (U.transpose() * U - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff());
  return worst;
}

/// Simbody's operators at q: the translational (or rotational) block of J A^-1 J^T in base axes.
Eigen::Matrix3d simbodyBlock(const std::shared_ptr<const RobotModel>& robot, const OperationalPoint& p, const Eigen::VectorXd& q,
                             bool rotational = false) {
  OperationalPoint full = p;
  full.task = TaskSelection::full();
  const Model m(robot, {full}, ModelRoute::Simbody);
  Data d(m);
  compute(m, d, q, Eigen::VectorXd::Zero(robot->nv()));
  const auto& osm = d.result(0);
  const Eigen::MatrixXd Ainv_JT = osm.joint.A.ldlt().solve(osm.task.J.transpose());
  const Eigen::MatrixXd full_inverse = osm.task.J * Ainv_JT;
  return rotational ? Eigen::Matrix3d(full_inverse.bottomRightCorner<3, 3>()) : Eigen::Matrix3d(full_inverse.topLeftCorner<3, 3>());
}

TEST(ViewScene, EllipsoidAxesAreTheEffectiveMassesOfSimbodysOperatorsAndPosesAgreeWithTheKernel) {
  test::RandomConfigurations rc;
  for (const std::string name : {"panda", "puma560", "stanford_arm"}) {
    SCOPED_TRACE(name);
    auto robot = shipped(name);
    const OperationalPoint p = pointOf(name);
    RobotScene scene(robot);
    std::vector<Eigen::VectorXd> qs = rc.sweep(*robot, 6);
    for (const Eigen::VectorXd& q : qs) scene.addConfiguration(q, {p});
    const nlohmann::json j = nlohmann::json::parse(scene.json(name));
    ASSERT_EQ(j["frames"].size(), qs.size());
    const auto names = robot->linkNames();
    const std::size_t tip = static_cast<std::size_t>(std::find(names.begin(), names.end(), p.link) - names.begin());
    const Model kernel(robot, {p});
    Data kd(kernel);
    for (std::size_t f = 0; f < qs.size(); ++f) {
      const nlohmann::json& fr = j["frames"][f];
      // The tip link's pose carries the point where the kernel's recursion puts it.
      compute(kernel, kd, qs[f], Eigen::VectorXd::Zero(robot->nv()));
      const nlohmann::json& P = fr["poses"][tip];
      Eigen::Matrix3d R;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R(r, c) = P[3 * r + c].get<double>();
      const Eigen::Vector3d x = R * p.p_L + Eigen::Vector3d(P[9], P[10], P[11]);
      EXPECT_LT((x - kd.result(0).task.p_BP).norm(), 1e-12) << "frame " << f;
      EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      // The translational ellipsoid, axis by axis, against Simbody's J A^-1 J^T.
      const Eigen::Matrix3d B = simbodyBlock(robot, p, qs[f]);
      int found = 0, rotational = 0;
      const Eigen::Matrix3d B_rot = simbodyBlock(robot, p, qs[f], true);
      for (const auto& o : fr["overlays"])
        if (o["type"] == "ellipsoid" && o["kind"] == "rotational") {  // kg m^2 about the rotation axes
          ++rotational;
          EXPECT_LT(ellipsoidResidual(o, B_rot), 1e-8) << "frame " << f;
        }
      EXPECT_EQ(rotational, p.task.size() == 6 ? 1 : 0) << "frame " << f;
      for (const auto& o : fr["overlays"])
        if (o["type"] == "ellipsoid" && o["kind"] == "translational") {
          ++found;
          EXPECT_LT(ellipsoidResidual(o, B), 1e-8) << "frame " << f;
          EXPECT_LT((v3(o["centre"]) - x).norm(), 1e-12);
          // semi-axis = s sqrt(m), one s for the whole scene, or capped (and flagged) beyond the cap
          const double s = o["scale"].get<double>();
          for (int k = 0; k < 3; ++k) {
            if (o["infinite"][k].get<bool>()) continue;
            const double want = s * std::sqrt(o["values"][k].get<double>());
            if (o["capped"][k].get<bool>()) {
              EXPECT_GT(want, o["semi"][k].get<double>());
            } else {
              EXPECT_NEAR(o["semi"][k].get<double>(), want, 1e-12);
            }
          }
        }
      EXPECT_EQ(found, 1) << "frame " << f;
    }
  }
}

// The checker above is evidence only if it rejects wrong ellipsoids: the eigenvalues of
// Lambda^-1 drawn as masses (1/m for m), the axes of another configuration, and the rotational
// block drawn as the translational one.
TEST(ViewScene, TheEllipsoidCheckerRejectsNamedWrongEllipsoids) {
  auto robot = shipped("panda");
  const OperationalPoint p = pointOf("panda");
  test::RandomConfigurations rc;
  const Eigen::VectorXd q1 = rc.q(*robot), q2 = rc.q(*robot);
  const Eigen::Matrix3d B1 = simbodyBlock(robot, p, q1), B2 = simbodyBlock(robot, p, q2);
  auto asJson = [](const SceneEllipsoid& e) {
    nlohmann::json j;
    for (int k = 0; k < 3; ++k) {
      j["axes"].push_back({e.axes(0, k), e.axes(1, k), e.axes(2, k)});
      j["values"].push_back(e.values(k));
      j["infinite"].push_back(std::isinf(e.values(k)));
    }
    return j;
  };
  const SceneEllipsoid right = studies::ellipsoidFromInverse(B1, Eigen::Vector3d::Zero(), "translational");
  EXPECT_LT(ellipsoidResidual(asJson(right), B1), 1e-9);
  SceneEllipsoid mu_as_mass = right;  // mutation 1: m_k = mu_k
  for (int k = 0; k < 3; ++k) mu_as_mass.values(k) = 1.0 / right.values(k);
  EXPECT_GT(ellipsoidResidual(asJson(mu_as_mass), B1), 0.1);
  const SceneEllipsoid other = studies::ellipsoidFromInverse(B2, Eigen::Vector3d::Zero(), "translational");
  EXPECT_GT(ellipsoidResidual(asJson(other), B1), 0.01);  // mutation 2: another configuration's
  SceneEllipsoid swapped = right;  // mutation 3: two axes exchanged, masses kept
  swapped.axes.col(0) = right.axes.col(2);
  swapped.axes.col(2) = right.axes.col(0);
  EXPECT_GT(ellipsoidResidual(asJson(swapped), B1), 0.1);
}

TEST(ViewScene, APlanarTasksEllipsoidIsFlatAndTheScaleAndKeyAreStated) {
  auto robot = shipped("planar_2r");
  const OperationalPoint p = pointOf("planar_2r");
  RobotScene scene(robot);
  scene.addConfiguration((Eigen::VectorXd(2) << 0.3, 1.1).finished(), {p});
  const nlohmann::json j = nlohmann::json::parse(scene.json("2R"));
  const nlohmann::json* e = nullptr;
  for (const auto& o : j["frames"][0]["overlays"])
    if (o["type"] == "ellipsoid") e = &o;
  ASSERT_NE(e, nullptr);
  EXPECT_EQ((*e)["values"][2].get<double>(), 0.0);       // z: no force row, no mass
  EXPECT_NEAR(std::abs(v3((*e)["axes"][2]).z()), 1.0, 1e-12);
  EXPECT_GT((*e)["values"][1].get<double>(), 0.0);
  ASSERT_FALSE(j["keys"].empty());
  const std::string key = j["keys"][0]["text"];
  EXPECT_NE(key.find("m/sqrt(kg)"), std::string::npos) << key;
  // With one ellipsoid, the chosen scale puts its largest semi-axis at a quarter of the robot's
  // size (the sum of its joint offsets), rounded down to 1-2-5: within a factor 2.5 below.
  double reach = 0;
  for (const auto& o : robot->jointOrigins()) reach += o.norm();
  EXPECT_LE((*e)["semi"][0].get<double>(), 0.25 * reach + 1e-12);
  EXPECT_GE((*e)["semi"][0].get<double>(), 0.25 * reach / 2.5 - 1e-12);
  // A given scale is used as given.
  SceneOptions o;
  o.translational_scale = 0.125;
  RobotScene fixed(robot, o);
  fixed.addConfiguration((Eigen::VectorXd(2) << 0.3, 1.1).finished(), {p});
  const nlohmann::json jf = nlohmann::json::parse(fixed.json("2R"));
  for (const auto& ov : jf["frames"][0]["overlays"])
    if (ov["type"] == "ellipsoid") {
      EXPECT_NEAR(ov["semi"][0].get<double>(), 0.125 * std::sqrt(ov["values"][0].get<double>()), 1e-14);
    }
}

TEST(ViewScene, DsIsMarkedExactlyWhereASingularityFactorIsInsideItsNeighbourhood) {
  for (const std::string name : {"puma560", "panda"}) {
    SCOPED_TRACE(name);
    auto robot = shipped(name);
    const OperationalPoint p = pointOf(name);
    const auto factors = findSingularities(*robot, p);
    ASSERT_TRUE(factors);
    test::RandomConfigurations rc;
    std::vector<Eigen::VectorXd> qs = rc.sweep(*robot, 8);
    Eigen::VectorXd stretched = findShippedRobot(name).nominal_q;  // a wrist or elbow singularity
    for (Eigen::Index i = 0; i < stretched.size(); ++i) {
      Eigen::VectorXd q = stretched;
      q(i) = 0;
      qs.push_back(q);
    }
    qs.push_back(Eigen::VectorXd::Zero(robot->nq()));
    RobotScene scene(robot);
    for (const auto& q : qs) scene.addConfiguration(q, {p});
    const nlohmann::json j = nlohmann::json::parse(scene.json(name));
    int inside_count = 0;
    for (std::size_t f = 0; f < qs.size(); ++f) {
      bool inside = false;
      for (const auto& s : factors->evaluate(robot->normalizedQ(qs[f]), 0.05).factors) inside = inside || s.inside();
      const nlohmann::json& fr = j["frames"][f];
      bool ring = false;
      for (const auto& o : fr["overlays"]) ring = ring || o["type"] == "ring";
      const std::string banner = fr.value("banner", "");
      EXPECT_EQ(inside, banner.find("inside D_s") != std::string::npos) << "frame " << f << ": " << banner;
      if (inside) {
        EXPECT_TRUE(ring);
      }
      inside_count += inside;
    }
    EXPECT_GT(inside_count, 0) << "no configuration of the sweep is inside D_s: the test shows nothing";
  }
}

const nlohmann::json* ellipsoidLabelled(const nlohmann::json& frame, const std::string& label) {
  for (const auto& o : frame["overlays"])
    if (o["type"] == "ellipsoid" && o["label"] == label) return &o;
  return nullptr;
}

Eigen::Matrix3d inverseMass(const nlohmann::json& e) {  // U diag(1/m) U^T, 1/inf = 0, an absent axis 0
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    if (e["infinite"][k].get<bool>()) continue;
    const double m = e["values"][k].get<double>();
    if (m > 0) B += v3(e["axes"][k]) * v3(e["axes"][k]).transpose() / m;
  }
  return B;
}

// Theorem 2 drawn: the mini alone's ellipsoid is J_m A_mm^-1 J_m^T of the combined system with
// the macro locked (Simbody's operators, another route than the mini's own model), and the
// combined ellipsoid lies inside it (B_combined - B_mini >= 0 for the inverse masses).
TEST(ViewScene, AMacroMiniSceneDrawsTheMiniAloneAroundTheCombinedSystem) {
  for (const std::string name : {"spatial_3r_on_puma", "planar_3r_on_3r"}) {
    SCOPED_TRACE(name);
    const ShippedMacroMini mm = findShippedMacroMini(name);
    const nlohmann::json j = nlohmann::json::parse(
        studies::macroMiniScene(mm.spec, mm.operationalPoint(), mm.miniPoint(), mm.nominal_q, {}, mm.name));
    const nlohmann::json& f = j["frames"][0];
    const nlohmann::json* whole = ellipsoidLabelled(f, "translational");
    const nlohmann::json* mini = ellipsoidLabelled(f, "the mini alone");
    ASSERT_TRUE(whole && mini);
    auto robot = std::make_shared<const RobotModel>(RobotModel::fromUrdfString(composeMacroMini(mm.spec).urdf_xml, name));
    OperationalPoint full = mm.operationalPoint();
    full.task = TaskSelection::full();
    const Model m(robot, {full}, ModelRoute::Simbody);
    Data d(m);
    compute(m, d, mm.nominal_q, Eigen::VectorXd::Zero(robot->nv()));
    const CoordinatePartition part = partitionCoordinates(*robot);
    const auto& osm = d.result(0);
    const auto n = static_cast<Eigen::Index>(part.mini.size());
    Eigen::MatrixXd J_m(6, n), A_mm(n, n);
    for (Eigen::Index a = 0; a < n; ++a) {
      J_m.col(a) = osm.task.J.col(part.mini[static_cast<std::size_t>(a)]);
      for (Eigen::Index b = 0; b < n; ++b)
        A_mm(a, b) = osm.joint.A(part.mini[static_cast<std::size_t>(a)], part.mini[static_cast<std::size_t>(b)]);
    }
    Eigen::Matrix3d B_mini = (J_m * A_mm.ldlt().solve(J_m.transpose())).topLeftCorner<3, 3>();
    std::vector<int> axes;
    forceRows(mm.miniPoint().task, &axes);
    for (int r = 0; r < 3; ++r)  // a planar task: only its force rows are drawn
      if (std::find(axes.begin(), axes.end(), r) == axes.end()) B_mini.row(r).setZero(), B_mini.col(r).setZero();
    EXPECT_LT(ellipsoidResidual(*mini, B_mini), 1e-8);
    const Eigen::Matrix3d gap = inverseMass(*whole) - inverseMass(*mini);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(gap).eigenvalues().minCoeff(), -1e-9 * inverseMass(*mini).norm());
    EXPECT_NE(j["keys"].dump().find("Theorem 2"), std::string::npos);
  }
}

// Theorem 3 drawn: the augmented object's ellipsoid (Lambda_+ by addition) against Simbody's
// closed chain (the constrained route), and one ellipsoid per arm, the object's, the grasp triads.
TEST(ViewScene, AMultiArmSceneDrawsLambdaPlusAsTheClosedChainHasIt) {
  for (const std::string name : {"two_panda", "two_planar_3r", "three_planar_3r"}) {
    SCOPED_TRACE(name);
    const ShippedMultiArm ma = findShippedMultiArm(name);
    const nlohmann::json j =
        nlohmann::json::parse(studies::multiArmScene(ma.spec, ma.task, ma.R_WO, ma.p_WO, ma.gravity, {}, ma.name));
    const nlohmann::json& f = j["frames"][0];
    const AugmentedObjectAnalysis an(ma.spec, ma.task, ma.gravity);
    const Eigen::VectorXd q = assembleMultiArm(an.model(), an.system(), ma.spec, ma.R_WO, ma.p_WO);
    const AugmentedObjectReport r = an.at(q, Eigen::VectorXd::Zero(an.model().nv()));
    const Eigen::MatrixXd inv = r.constrained.Lambda.completeOrthogonalDecomposition().pseudoInverse();
    std::vector<int> axes;
    const std::vector<int> rows = forceRows(an.objectPoint().task, &axes);
    Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
    for (std::size_t a = 0; a < rows.size(); ++a)
      for (std::size_t b = 0; b < rows.size(); ++b) B(axes[a], axes[b]) = inv(rows[a], rows[b]);
    const nlohmann::json* plus = ellipsoidLabelled(f, "Lambda_+");
    ASSERT_TRUE(plus);
    EXPECT_LT(ellipsoidResidual(*plus, B), 1e-7);
    int arms = 0, triads = 0;
    for (const auto& o : f["overlays"]) {
      arms += o["type"] == "ellipsoid" && o["label"].get<std::string>().find("(arm ") != std::string::npos;
      triads += o["type"] == "triad";
    }
    EXPECT_EQ(arms, static_cast<int>(ma.spec.arms.size()));
    EXPECT_EQ(triads, static_cast<int>(ma.spec.arms.size()));
    EXPECT_TRUE(ellipsoidLabelled(f, "Lambda_L (the object)"));
  }
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("opspace_view_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// An ASCII STL of one triangle.
void writeStl(const fs::path& p) {
  std::ofstream(p) << "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\nvertex 0 0.1 0\nendloop\nendfacet\nendsolid t\n";
}

std::string meshUrdf(const std::string& mesh_a, const std::string& mesh_b) {
  return R"(<robot name="meshy">
  <link name="base"><visual><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry>
    <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual></link>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename=")" + mesh_a + R"(" scale="2 2 2"/></geometry></visual>
    <visual><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.03" length="0.4"/></geometry></visual></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename=")" + mesh_b + R"("/></geometry></visual>
    <visual><geometry><sphere radius="0.04"/></geometry></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>)";
}

TEST(ViewScene, VisualGeometryMeshesByPackagePathAndCapsulesWithANoticeWhenAMeshIsMissing) {
  const fs::path d = scratch("meshes");
  fs::create_directories(d / "pkgs" / "my_robot" / "meshes");
  writeStl(d / "pkgs" / "my_robot" / "meshes" / "l1.stl");
  std::ofstream(d / "robot.urdf") << meshUrdf("package://my_robot/meshes/l1.stl", "package://my_robot/meshes/gone.stl");
  auto robot = std::make_shared<const RobotModel>(RobotModel::fromUrdfFile((d / "robot.urdf").string()));
  ASSERT_EQ(robot->visuals().size(), 5u);
  for (const std::vector<std::string>& paths :
       {std::vector<std::string>{(d / "pkgs").string()}, std::vector<std::string>{"my_robot=" + (d / "pkgs" / "my_robot").string()},
        std::vector<std::string>{(d / "pkgs" / "my_robot").string()}}) {
    SceneOptions o;
    o.package_paths = paths;
    RobotScene scene(robot, o);
    scene.addPoses(Eigen::VectorXd::Zero(2));
    const nlohmann::json j = nlohmann::json::parse(scene.json("meshy"));
    const nlohmann::json& links = j["links"];
    ASSERT_EQ(links.size(), 3u);
    EXPECT_EQ(links[0]["shapes"][0]["type"], "box");
    EXPECT_NEAR(links[0]["shapes"][0]["colour"][0].get<double>(), 0.5, 1e-12);
    EXPECT_EQ(links[1]["shapes"][0]["type"], "mesh");  // resolved, embedded, scaled
    EXPECT_EQ(links[1]["shapes"][0]["format"], "stl");
    EXPECT_EQ(links[1]["shapes"][0]["scale"][0].get<double>(), 2.0);
    EXPECT_EQ(links[1]["shapes"][1]["type"], "cylinder");
    EXPECT_NEAR(links[1]["shapes"][1]["pose"][11].get<double>(), 0.2, 1e-12);
    // l2's mesh is missing: its sphere stays, and capsules (a sphere: l2 has no child) are added
    bool fallback = false;
    for (const auto& s : links[2]["shapes"]) fallback = fallback || s["type"] == "sphere";
    EXPECT_TRUE(fallback);
    ASSERT_EQ(j["notices"].size(), 1u);
    const std::string n = j["notices"][0];
    EXPECT_NE(n.find("link 'l2'"), std::string::npos) << n;
    EXPECT_NE(n.find("gone.stl"), std::string::npos) << n;
    EXPECT_NE(n.find("capsules"), std::string::npos) << n;
  }
  // Without a package path both meshes fall back, and the notice says how to resolve them.
  RobotScene none(robot);
  none.addPoses(Eigen::VectorXd::Zero(2));
  const nlohmann::json j = nlohmann::json::parse(none.json("meshy"));
  ASSERT_EQ(j["notices"].size(), 2u);
  EXPECT_NE(j["notices"][0].get<std::string>().find("--package-path"), std::string::npos);
  EXPECT_EQ(j["links"][1]["shapes"][1]["type"], "capsule");  // l1 -> j2's origin
  EXPECT_NEAR(j["links"][1]["shapes"][1]["to"][2].get<double>(), 0.4, 1e-12);
  // A relative mesh name is found beside the URDF; an unsupported format is a notice.
  std::ofstream(d / "robot2.urdf") << meshUrdf("pkgs/my_robot/meshes/l1.stl", "pkgs/my_robot/meshes/l1.obj");
  std::ofstream(d / "pkgs/my_robot/meshes/l1.obj") << "v 0 0 0\n";
  RobotScene rel(std::make_shared<const RobotModel>(RobotModel::fromUrdfFile((d / "robot2.urdf").string())));
  rel.addPoses(Eigen::VectorXd::Zero(2));
  const nlohmann::json jr = nlohmann::json::parse(rel.json("meshy"));
  EXPECT_EQ(jr["links"][1]["shapes"][0]["type"], "mesh");
  ASSERT_EQ(jr["notices"].size(), 1u);
  EXPECT_NE(jr["notices"][0].get<std::string>().find("format '.obj'"), std::string::npos);
  fs::remove_all(d);
}

TEST(ViewScene, BadInputNamesTheOptionOrTheFolder) {
  auto robot = shipped("planar_2r");
  auto bad = [&](SceneOptions o, const std::string& words) {
    try {
      RobotScene s(robot, o);
      ADD_FAILURE() << "accepted: " << words;
    } catch (const BadInput& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  SceneOptions o;
  o.translational_scale = -1;
  bad(o, "--ellipsoid-scale");
  o = {};
  o.eta = 0;
  bad(o, "--eta");
  o = {};
  o.width = 10;
  bad(o, "--size");
  o = {};
  o.package_paths = {"name="};
  bad(o, "--package-path");
  RobotScene s(robot);
  EXPECT_THROW(s.addPoses(Eigen::VectorXd::Zero(3)), BadInput);  // planar_2r has 2
  EXPECT_THROW(s.addPoses((Eigen::VectorXd(2) << 0.0, std::numeric_limits<double>::quiet_NaN()).finished()), BadInput);
  EXPECT_THROW(s.json("empty"), BadInput);
  const fs::path d = scratch("runs");
  auto badRun = [&](const fs::path& folder, const std::string& words) {
    try {
      studies::runScene(folder);
      ADD_FAILURE() << "accepted " << folder;
    } catch (const BadInput& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  badRun(d / "nowhere", "does not exist");
  std::ofstream(d / "trajectory.csv") << "t\n0\n";
  badRun(d, "has no manifest.json");
  std::ofstream(d / "manifest.json") << "{ not json";
  badRun(d, "not JSON");
  std::ofstream(d / "manifest.json") << R"({"study": "panda_lambda_eigenvalues"})";
  badRun(d, "not a simulation run");
  std::ofstream(d / "manifest.json") << R"({"study": "simulate", "scenario": {"file": "/nonexistent/x.toml", "fnv1a64": "0"}})";
  badRun(d, "is gone or changed");
  fs::remove_all(d);
}

}  // namespace
}  // namespace opspace
