#include <opspace/model/multi_arm.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include <opspace/model/detail/urdf_compose.hpp>

namespace opspace {

namespace {
bool isRotation(const Eigen::Matrix3d& R) {
  return R.allFinite() && (R.transpose() * R).isIdentity(1e-9) && R.determinant() > 0;
}
std::string armName(size_t k) { return "arm" + std::to_string(k + 1); }
}  // namespace

MultiArmSystem composeMultiArm(const MultiArmSpec& spec) {
  if (spec.arms.size() < 2) throw BadInput(spec.name + ": a multi-arm system needs at least two arms");
  const HeldObject& o = spec.object;
  if (!(o.mass > 0) || !(o.size.array() > 0).all() || !o.size.allFinite() || !o.point.allFinite())
    throw BadInput(spec.name + ": the object needs a positive mass and positive, finite box sizes");
  UrdfComposer composer(spec.name, "world");
  MultiArmSystem sys;
  for (size_t k = 0; k < spec.arms.size(); ++k) {
    const ArmMount& a = spec.arms[k];
    const std::string who = spec.name + ": " + armName(k) + " (" + a.source + ")";
    if (!isRotation(a.R_base) || !isRotation(a.R_grasp) || !a.p_base.allFinite() || !a.p_grasp.allFinite())
      throw BadInput(who + ": the base and grasp transforms must be finite rigid transforms");
    const RobotModel arm = RobotModel::fromUrdfString(a.urdf_xml, a.source);
    if (!arm.hasLink(a.tip_link)) throw BadInput(who + ": no tip link '" + a.tip_link + "'");
    if (a.q_guess.size() != arm.nq())
      throw BadInput(who + ": q_guess has " + std::to_string(a.q_guess.size()) + " values, the arm has " +
                                  std::to_string(arm.nq()));
    const std::string prefix = armName(k) + "/";
    const std::string root = composer.append(a.urdf_xml, prefix, a.source);
    composer.fixedJoint(prefix + "base_weld", "world", root, a.p_base, a.R_base);
    sys.prefixes.push_back(prefix);
    sys.tip_links.push_back(prefix + a.tip_link);
    LoopWeld w;
    w.name = prefix + "grasp";
    w.link_a = prefix + a.tip_link;
    w.link_b = sys.object_link;
    w.R_b = a.R_grasp;
    w.p_b = a.p_grasp;
    sys.options.loop_welds.push_back(w);
  }
  composer.freeBox(sys.object_link, o.mass, o.size, "object_free", "world", o.planar);
  sys.urdf_xml = composer.str();
  return sys;
}

std::vector<int> armCoordinates(const RobotModel& model, const MultiArmSystem& sys, size_t k) {
  if (k >= sys.prefixes.size()) throw BadInput("armCoordinates: no arm " + std::to_string(k + 1));
  std::vector<int> idx;
  const auto& names = model.coordinateNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i].rfind(sys.prefixes[k], 0) == 0) idx.push_back(static_cast<int>(i));
  return idx;
}

Eigen::VectorXd assembleMultiArm(const RobotModel& model, const MultiArmSystem& sys, const MultiArmSpec& spec,
                                 const Eigen::Matrix3d& R_WO, const Eigen::Vector3d& p_WO, double tolerance) {
  if (!isRotation(R_WO) || !p_WO.allFinite()) throw BadInput(spec.name + ": the object pose must be a rigid transform");
  Eigen::VectorXd q = model.q(model.defaultState());  // unit quaternion for a floating object
  for (size_t k = 0; k < spec.arms.size(); ++k) {
    const std::vector<int> idx = armCoordinates(model, sys, k);
    for (size_t i = 0; i < idx.size(); ++i) q(idx[i]) = spec.arms[k].q_guess(static_cast<Eigen::Index>(i));
  }
  SimTK::State s = model.defaultState();
  model.setState(s, q, Eigen::VectorXd::Zero(model.nv()));
  const LinkFrame of = model.linkFrame(sys.object_link);
  const SimTK::MobilizedBody& object = model.matter().getMobilizedBody(SimTK::MobilizedBodyIndex(of.body));
  // The object's body frame may be offset from its link frame (LinkFrame), so place the body.
  const Eigen::Matrix3d R_WB = R_WO * of.R_BL.transpose();
  const Eigen::Vector3d p_WB = p_WO - R_WB * of.p_BL;
  SimTK::Mat33 Rm;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Rm(i, j) = R_WB(i, j);
  // setQToFitTransform wants the mobilizer's X_FM: X_GB = X_GF X_FM X_MB, the parent being Ground.
  const SimTK::Transform X_GB(SimTK::Rotation(Rm, true), SimTK::Vec3(p_WB(0), p_WB(1), p_WB(2)));
  const SimTK::Transform X_FM = ~object.getInboardFrame(s) * X_GB * object.getOutboardFrame(s);
  object.setQToFitTransform(s, X_FM);
  const auto& system = model.system();
  system.realize(s, SimTK::Stage::Position);
  {  // the object must now be where it was asked to be
    const SimTK::Transform& X = object.getBodyTransform(s);
    double e = 0;
    for (int i = 0; i < 3; ++i) e = std::max(e, std::abs(X.p()[i] - p_WB(i)));
    if (e > 1e-9) throw BadInput(spec.name + ": the object's joint cannot reach the requested pose (off by " + std::to_string(e) + " m; a planar object moves in the world x-y plane only)");
  }
  auto assemble = [&](SimTK::State& st, bool as_goal) {
    SimTK::Assembler assembler(system);
    assembler.setAccuracy(tolerance * 1e-2);
    assembler.lockMobilizer(object.getMobilizedBodyIndex());
    // As a weighted goal rather than as requirements: a planar system's welds hold 3 redundant
    // equations each, more than the free coordinates, which the requirement form rejects
    // ("not enough degrees of freedom"). The residual is checked below either way.
    if (as_goal) assembler.setSystemConstraintsWeight(1.0);
    try {
      assembler.assemble(st);
    } catch (const std::exception&) {
      // Reported below with the weld errors.
    }
    system.realize(st, SimTK::Stage::Position);
    return st.getQErr().size() ? st.getQErr().normInf() : 0.0;
  };
  if (s.getQErr().size() > 0 && s.getQErr().normInf() > tolerance) {
    SimTK::State first = s;
    if (assemble(first, false) <= tolerance) {
      s = first;
    } else {
      assemble(s, true);
      if (s.getQErr().normInf() > tolerance) assemble(s, false);  // polish from the goal solution
    }
    system.realize(s, SimTK::Stage::Position);
  }
  // Check each grasp: the weld's 6 position errors.
  const SimTK::Vector& err = s.getQErr();
  double worst = 0;
  size_t worst_k = 0;
  for (size_t k = 0; k < spec.arms.size() && err.size() >= static_cast<int>(6 * spec.arms.size()); ++k) {
    double e = 0;
    for (int i = 0; i < 6; ++i) e = std::max(e, std::abs(err[static_cast<int>(6 * k) + i]));
    if (e > worst) {
      worst = e;
      worst_k = k;
    }
  }
  // Simbody's weld orientation error vanishes for a half-turn too, so a converged assembly
  // can still hold a grasp flipped by pi: check each grasp's full relative rotation.
  auto pose = [&](const std::string& link, const Eigen::Matrix3d& R_LF, const Eigen::Vector3d& p_LF) {
    const LinkFrame lf = model.linkFrame(link);
    const SimTK::Transform& X = model.matter().getMobilizedBody(SimTK::MobilizedBodyIndex(lf.body)).getBodyTransform(s);
    Eigen::Matrix3d R_GB;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R_GB(i, j) = X.R().asMat33()(i, j);
    const Eigen::Vector3d p_GB(X.p()[0], X.p()[1], X.p()[2]);
    return std::pair<Eigen::Matrix3d, Eigen::Vector3d>{R_GB * lf.R_BL * R_LF, p_GB + R_GB * (lf.p_BL + lf.R_BL * p_LF)};
  };
  for (size_t k = 0; k < spec.arms.size(); ++k) {
    const auto [R_tip, p_tip] = pose(sys.tip_links[k], Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    const auto [R_g, p_g] = pose(sys.object_link, spec.arms[k].R_grasp, spec.arms[k].p_grasp);
    const double angle = Eigen::AngleAxisd(R_tip.transpose() * R_g).angle();
    const double e = std::max(angle, (p_tip - p_g).cwiseAbs().maxCoeff());
    if (e > worst) {
      worst = e;
      worst_k = k;
    }
  }
  if (!(worst <= tolerance))
    throw std::runtime_error(spec.name + ": the grasp of " + armName(worst_k) + " is unreachable at this object pose: weld error " +
                             std::to_string(worst) + " after assembly (from its q_guess)" +
                             (std::abs(worst - M_PI) < 1e-3 ? "; a rotation error of pi is the half-turn alias of the weld, "
                                                               "so a q_guess closer to the grasp may reach it"
                                                             : ""));
  return model.q(s);
}

std::string armAloneUrdf(const MultiArmSpec& spec, size_t k) {
  if (k >= spec.arms.size()) throw BadInput("armAloneUrdf: no arm " + std::to_string(k + 1));
  const ArmMount& a = spec.arms[k];
  const std::string ground = unusedLinkName(a.urdf_xml, "world");  // an arm whose own root is "world" keeps it
  UrdfComposer composer(spec.name + "_" + armName(k), ground);
  const std::string root = composer.append(a.urdf_xml, "", a.source);
  composer.fixedJoint("base_weld", ground, root, a.p_base, a.R_base);
  return composer.str();
}

}  // namespace opspace
