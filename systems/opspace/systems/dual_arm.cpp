#include <opspace/systems/dual_arm.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Geometry>
#include <stdexcept>

#include <opspace/model/detail/urdf_compose.hpp>
#include <opspace/dynamics/task_jacobian.hpp>

namespace opspace {

DualArmSystem makeDualArm(const DualArmSpec& spec) {
  if (!(spec.separation > 0) || !(spec.object_mass > 0) || !(spec.object_height > 0))
    throw BadInput("dual arm: separation, object mass and height must be positive");
  // Where the tip is when an arm sits at the origin in q_arm.
  const RobotModel arm = RobotModel::fromUrdfFile(spec.arm_urdf);
  if (spec.q_arm.size() != arm.nq())
    throw BadInput("dual arm: q_arm has " + std::to_string(spec.q_arm.size()) + " values, the arm has " +
                                std::to_string(arm.nq()));
  SimTK::State s = arm.defaultState();
  arm.setState(s, spec.q_arm, Eigen::VectorXd::Zero(arm.nv()));
  OperationalPoint tip;
  tip.link = spec.tip_link;
  TaskKinematics tk;
  computeTaskKinematics(arm, s, tip, tk);

  const Eigen::Vector3d offset(0, spec.separation / 2, 0);
  const Eigen::Vector3d p_l = tk.p_BP + offset, p_r = tk.p_BP - offset;
  const Eigen::Matrix3d R_WF = tk.R_BL;
  // The object frame: y from the right tip to the left tip, z towards world z.
  Eigen::Matrix3d R_WO;
  const Eigen::Vector3d y = (p_l - p_r).normalized();
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(y) * y;
  if (z.norm() < 1e-6) throw BadInput("dual arm: the tips are aligned with world z");
  z.normalize();
  R_WO << y.cross(z), y, z;
  const Eigen::Vector3d p_O = 0.5 * (p_l + p_r) - R_WO * Eigen::Vector3d(0, 0, spec.object_height / 2);

  UrdfComposer composer("dual_" + arm.name());
  const std::string arm_xml = readUrdfFile(spec.arm_urdf);
  const struct { const char* prefix; double y; } sides[] = {{"left/", spec.separation / 2}, {"right/", -spec.separation / 2}};
  for (const auto& side : sides) {
    const std::string root = composer.append(arm_xml, side.prefix, spec.arm_urdf);
    composer.fixedJoint(std::string(side.prefix) + "base_weld", "world", root, Eigen::Vector3d(0, side.y, 0),
                        Eigen::Matrix3d::Identity());
  }
  // The object: a uniform box, 0.1 m x (tip distance) x height.
  composer.freeBox("object", spec.object_mass, Eigen::Vector3d(0.1, (p_l - p_r).norm(), spec.object_height), "object_free", "world",
                   false);

  DualArmSystem sys;
  sys.urdf_xml = composer.str();
  sys.left_tip = "left/" + spec.tip_link;
  sys.right_tip = "right/" + spec.tip_link;
  for (const auto& [tip_name, p_F] : {std::pair{sys.left_tip, p_l}, std::pair{sys.right_tip, p_r}}) {
    LoopWeld w;
    w.name = tip_name + "_grasp";
    w.link_a = tip_name;  // the tip's own frame
    w.link_b = "object";
    w.R_b = R_WO.transpose() * R_WF;
    w.p_b = R_WO.transpose() * (p_F - p_O);
    sys.options.loop_welds.push_back(w);
  }
  const Eigen::Quaterniond q_O(R_WO);
  sys.q0.resize(2 * arm.nq() + 7);
  sys.q0 << spec.q_arm, spec.q_arm, q_O.w(), q_O.x(), q_O.y(), q_O.z(), p_O;
  return sys;
}

}  // namespace opspace
