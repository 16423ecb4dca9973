// The scenes of composed systems (scene.hpp): a macro/mini with the mini alone's ellipsoid
// beside the combined one (Theorem 2), and a multi-arm closed chain with the augmented object's
// Lambda_+ and each part's Lambda_i, Lambda_L at the object's point and the grasp frames
// (Theorem 3).

#include <Eigen/Dense>
#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include <opspace/analysis/augmented_object.hpp>
#include <opspace/analysis/inertia_ellipsoid.hpp>
#include <opspace/compute.hpp>
#include <opspace/data.hpp>
#include <opspace/errors.hpp>
#include <opspace/model.hpp>
#include <opspace/model/macro_mini.hpp>
#include <opspace/model/multi_arm.hpp>
#include <opspace/studies/view/scene.hpp>

namespace opspace::studies {
namespace {

SceneEllipsoid ellipsoidOf(const Eigen::MatrixXd& inverse, const OperationalPoint& p, const Eigen::Vector3d& centre,
                           const std::string& label, const std::string& colour) {
  SceneEllipsoid e = forceEllipsoid(inverse, p.task, p.R_BT, centre);
  e.label = label;
  e.colour = colour;
  return e;
}

/// The inverse of a Lambda that may be singular (an arm alone near its singularity).
Eigen::MatrixXd inverseOf(const Eigen::MatrixXd& Lambda) {
  return Eigen::MatrixXd(Lambda.completeOrthogonalDecomposition().pseudoInverse());
}

std::string rgbName(const std::string& colour) {
  if (colour == "#2a7fd4") return "blue";
  if (colour == "#2ca02c") return "green";
  if (colour == "#9467bd") return "purple";
  if (colour == "#8c564b") return "brown";
  if (colour == "#7f7f7f") return "grey";
  if (colour == "#17becf") return "cyan";
  if (colour == "#bcbd22") return "olive";
  return colour;
}

const char* const kPalette[] = {"#2ca02c", "#9467bd", "#8c564b", "#17becf", "#bcbd22"};

}  // namespace

std::string macroMiniScene(const MacroMiniSpec& spec, const OperationalPoint& point, const OperationalPoint& mini_point,
                              const Eigen::VectorXd& q, SceneOptions options, const std::string& name) {
  const MacroMiniSystem sys = composeMacroMini(spec);
  auto robot = std::make_shared<const RobotModel>(RobotModel::fromUrdfString(sys.urdf_xml, spec.name));
  const CoordinatePartition part = partitionCoordinates(*robot);
  if (q.size() != robot->nq())
    throw BadInput("--q has " + std::to_string(q.size()) + " values; " + name + " has " + std::to_string(robot->nq()) +
                   " coordinates (macro then mini)");
  options.rotational = false;  // Theorem 2 is drawn on the translational ellipsoids
  RobotScene scene(robot, options);
  const int f = scene.addConfiguration(q, {point});
  // The mini alone, its base welded where the mount frame is at q.
  const auto names = robot->linkNames();
  const auto it = std::find(names.begin(), names.end(), sys.mount_link);
  if (it == names.end()) throw BadInput(name + ": no mount link '" + sys.mount_link + "'");
  const auto poses = robot->linkPoses(q);
  const auto& [R_WM, p_WM] = poses[static_cast<std::size_t>(it - names.begin())];
  const Eigen::Matrix3d R_WB = R_WM * spec.mount_R;
  const Eigen::Vector3d p_WB = p_WM + R_WM * spec.mount_xyz;
  auto mini = std::make_shared<const RobotModel>(RobotModel::fromUrdfString(miniAloneUrdf(spec, R_WB, p_WB), spec.name + " (mini alone)"));
  Eigen::VectorXd qm(static_cast<Eigen::Index>(part.mini.size()));
  for (std::size_t k = 0; k < part.mini.size(); ++k) qm(static_cast<Eigen::Index>(k)) = q(part.mini[k]);
  const Model whole(robot, {point}), alone(mini, {mini_point});
  Data dw(whole), da(alone);
  compute(whole, dw, robot->normalizedQ(q), Eigen::VectorXd::Zero(robot->nv()));
  compute(alone, da, mini->normalizedQ(qm), Eigen::VectorXd::Zero(mini->nv()));
  const Eigen::Vector3d x = dw.result(0).task.p_BP, x_alone = da.result(0).task.p_BP;
  if ((x - x_alone).norm() > 1e-9 * std::max(1.0, x.norm()))
    throw std::runtime_error(name + ": the mini alone's point is not where the combined system's is");
  SceneEllipsoid outer = ellipsoidOf(da.result(0).Lambda_inv, mini_point, x, "the mini alone", "#2ca02c");
  outer.opacity = 0.15;
  scene.addEllipsoid(f, outer);
  scene.addKey("Theorem 2 (section 6): the macro/mini's ellipsoid (blue) lies inside the mini's alone (green, its base "
               "welded where the mount is): adding the macro never adds effective mass");
  return scene.json(name + ": the macro/mini and the mini alone", "", name);
}

std::string multiArmScene(const MultiArmSpec& spec, const TaskSelection& task, const Eigen::Matrix3d& R_WO,
                             const Eigen::Vector3d& p_WO, const Eigen::Vector3d& gravity, SceneOptions options,
                             const std::string& name) {
  auto analysis = std::make_shared<AugmentedObjectAnalysis>(spec, task, gravity);
  std::shared_ptr<const RobotModel> robot(analysis, &analysis->model());
  const Eigen::VectorXd q = assembleMultiArm(*robot, analysis->system(), spec, R_WO, p_WO);
  const AugmentedObjectReport r = analysis->at(q, Eigen::VectorXd::Zero(robot->nv()));
  options.rotational = false;
  RobotScene scene(robot, options);
  const int f = scene.addPoses(q);
  const OperationalPoint op = analysis->objectPoint();
  const auto names = robot->linkNames();
  const auto poses = robot->linkPoses(q);
  auto poseOf = [&](const std::string& link) {
    const auto it = std::find(names.begin(), names.end(), link);
    if (it == names.end()) throw BadInput(name + ": no link '" + link + "'");
    return poses[static_cast<std::size_t>(it - names.begin())];
  };
  const auto& [R_O, p_O] = poseOf(op.link);
  const Eigen::Vector3d x = R_O * op.p_L + p_O;
  scene.addMarker(f, x, 0.012, "#e07010");
  SceneEllipsoid plus = ellipsoidOf(inverseOf(r.additive.Lambda), op, x, "Lambda_+", "#2a7fd4");
  plus.opacity = 0.15;
  scene.addEllipsoid(f, plus);
  std::string parts;
  for (std::size_t i = 0; i < r.arms.size(); ++i) {
    const std::string colour = kPalette[i % 5];
    scene.addEllipsoid(f, ellipsoidOf(inverseOf(r.arms[i].Lambda), op, x,
                                      "Lambda_" + std::to_string(i + 1) + " (arm " + std::to_string(i + 1) + ")", colour));
    parts += ", arm " + std::to_string(i + 1) + "'s Lambda_" + std::to_string(i + 1) + " " + rgbName(colour);
  }
  scene.addEllipsoid(f, ellipsoidOf(inverseOf(r.object.Lambda), op, x, "Lambda_L (the object)", "#7f7f7f"));
  for (const std::string& tip : analysis->system().tip_links) {  // the grasp frames
    const auto& [R, p] = poseOf(tip);
    scene.addTriad(f, R, p, 0.08);
  }
  scene.addKey("Theorem 3 (section 7): Lambda_+ = Lambda_L + sum_i Lambda_i at the object's point: the augmented object "
               "(blue)" + parts + ", the object alone grey; the triads are the grasp frames");
  char residual[64];
  std::snprintf(residual, sizeof residual, "%.2e", r.lambda_error);
  scene.addKey(std::string("Lambda_+ by addition against Simbody's closed chain: relative difference ") + residual);
  return scene.json(name + ": the augmented object and its parts", "", name);
}

}  // namespace opspace::studies
