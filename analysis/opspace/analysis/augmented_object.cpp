#include <opspace/analysis/augmented_object.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <stdexcept>

#include <opspace/dynamics/augmented_object_model.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/dynamics/task_jacobian.hpp>

namespace opspace {

namespace {
double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const double scale = std::max(b.cwiseAbs().maxCoeff(), 1e-300);
  return (a - b).cwiseAbs().maxCoeff() / scale;
}
}  // namespace

struct AugmentedObjectAnalysis::Impl {
  MultiArmSpec spec;
  TaskSelection task;
  MultiArmSystem sys;
  std::unique_ptr<RobotModel> with_gravity, without_gravity;
  std::vector<std::unique_ptr<RobotModel>> arms;
  std::vector<std::vector<int>> coords;
};

AugmentedObjectAnalysis::AugmentedObjectAnalysis(const MultiArmSpec& spec, const TaskSelection& task,
                                                 const Eigen::Vector3d& gravity)
    : impl_(std::make_unique<Impl>()) {
  impl_->spec = spec;
  impl_->task = task;
  impl_->sys = composeMultiArm(spec);
  ModelOptions g = impl_->sys.options, zero = impl_->sys.options;
  g.gravity = gravity;
  zero.gravity = Eigen::Vector3d::Zero();
  impl_->with_gravity = std::make_unique<RobotModel>(RobotModel::fromUrdfString(impl_->sys.urdf_xml, spec.name, g));
  impl_->without_gravity = std::make_unique<RobotModel>(RobotModel::fromUrdfString(impl_->sys.urdf_xml, spec.name, zero));
  ModelOptions arm_options;
  arm_options.gravity = gravity;
  for (size_t k = 0; k < spec.arms.size(); ++k) {
    impl_->arms.push_back(std::make_unique<RobotModel>(
        RobotModel::fromUrdfString(armAloneUrdf(spec, k), spec.arms[k].source + " (alone)", arm_options)));
    impl_->coords.push_back(armCoordinates(*impl_->with_gravity, impl_->sys, k));
    if (static_cast<int>(impl_->coords.back().size()) != impl_->arms.back()->nq())
      throw BadInput(spec.name + ": arm " + std::to_string(k + 1) + "'s coordinates do not match its model");
  }
}

AugmentedObjectAnalysis::~AugmentedObjectAnalysis() = default;
const RobotModel& AugmentedObjectAnalysis::model() const { return *impl_->with_gravity; }
const MultiArmSystem& AugmentedObjectAnalysis::system() const { return impl_->sys; }

OperationalPoint AugmentedObjectAnalysis::objectPoint() const {
  OperationalPoint p;
  p.link = impl_->sys.object_link;
  p.p_L = impl_->spec.object.point;
  p.task = impl_->task;
  return p;
}

AugmentedObjectReport AugmentedObjectAnalysis::at(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot_in,
                                                  const AdditiveRoute& route) const {
  const RobotModel& mg = *impl_->with_gravity;
  const RobotModel& m0 = *impl_->without_gravity;
  if (q.size() != mg.nq() || qdot_in.size() != mg.nv()) throw BadInput("augmented object: q / qdot sizes");
  const OperationalPoint point = objectPoint();
  const std::vector<int>& rows = impl_->task.rows;
  const Eigen::Index m = static_cast<Eigen::Index>(rows.size());
  AugmentedObjectReport r;

  // A consistent velocity: project qdot onto the velocity constraints.
  SimTK::State s0 = m0.defaultState();
  m0.setState(s0, q, qdot_in);
  m0.system().projectU(s0, 1e-13);
  m0.system().realize(s0, SimTK::Stage::Velocity);
  const Eigen::VectorXd qdot = m0.qdot(s0);
  r.qdot = qdot;
  r.constraint_error = s0.getQErr().size() ? s0.getQErr().normInf() : 0.0;

  // --- the constrained route -------------------------------------------------------------
  auto objectAcceleration = [&](const RobotModel& model, const Eigen::VectorXd& v, const Eigen::VectorXd* wrench) {
    SimTK::State s = model.defaultState();
    model.setState(s, q, v);
    model.setJointForces(s, Eigen::VectorXd::Zero(model.nv()));
    model.clearLinkWrenches(s);
    if (wrench) model.setLinkWrench(s, point.link, point.p_L, *wrench);
    model.system().realize(s, SimTK::Stage::Acceleration);
    TaskKinematics tk;
    computeTaskKinematics(model, s, point, tk);
    return Eigen::VectorXd(tk.J * model.qddot(s) + tk.Jdot_qdot);
  };
  Eigen::MatrixXd Linv(m, m);
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(mg.nv());
  for (Eigen::Index j = 0; j < m; ++j) {
    Eigen::VectorXd w6 = Eigen::VectorXd::Zero(6);
    w6(rows[static_cast<size_t>(j)]) = 1.0;  // [f; m] rows match [v; w]
    Linv.col(j) = objectAcceleration(m0, rest, &w6);
  }
  Linv = 0.5 * (Linv + Linv.transpose());
  r.constrained.Lambda = Linv.inverse();
  r.constrained.mu = -r.constrained.Lambda * objectAcceleration(m0, qdot, nullptr);
  r.constrained.p = -r.constrained.Lambda * objectAcceleration(mg, rest, nullptr);
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.constrained.Lambda).eigenvalues();
  r.cond_Lambda = ev(m - 1) / ev(0);

  // --- the additive route -------------------------------------------------------------------
  // The object's own terms in closed form (toolkit/opspace/augmented_object_model).
  SimTK::State sg = mg.defaultState();
  mg.setState(sg, q, qdot);
  OperationalPoint origin = point;
  origin.p_L = Eigen::Vector3d::Zero();
  origin.task = TaskSelection::full();
  TaskKinematics to;
  computeTaskKinematics(mg, sg, origin, to);
  const HeldObject& o = impl_->spec.object;
  const Eigen::Vector3d w = (to.J_o * qdot).tail<3>();
  const OperationalTerms obj = route.object_terms ? route.object_terms(o, to.R_BL, w, mg.options().gravity, impl_->task)
                                                  : rigidObjectTerms(o, to.R_BL, w, mg.options().gravity, impl_->task);
  r.object = {obj.Lambda, obj.mu, obj.p};
  r.additive = r.object;
  for (size_t k = 0; k < impl_->arms.size(); ++k) {
    const RobotModel& arm = *impl_->arms[k];
    const ArmMount& mount = impl_->spec.arms[k];
    Eigen::VectorXd qk(arm.nq()), vk(arm.nv());
    for (size_t i = 0; i < impl_->coords[k].size(); ++i) {
      qk(static_cast<Eigen::Index>(i)) = q(impl_->coords[k][i]);
      vk(static_cast<Eigen::Index>(i)) = qdot(impl_->coords[k][i]);
    }
    SimTK::State sa = arm.defaultState();
    arm.setState(sa, qk, vk);
    OperationalPoint pk;
    pk.link = mount.tip_link;
    pk.p_L = mount.R_grasp.transpose() * (o.point - mount.p_grasp);  // P in the tip frame
    pk.task = impl_->task;
    OperationalSpaceModel osm;
    if (route.arm_model)
      osm = route.arm_model(arm, pk, qk, vk);
    else
      computeOperationalSpaceModel(arm, sa, pk, OperationalSpaceOptions{}, osm);
    if (osm.singular || !osm.Lambda || !osm.mu || !osm.p) {
      r.singular_arm = true;
      OperationalSpaceOptions damp;
      damp.inverse = RegularizedInverse::truncate();
      computeOperationalSpaceModel(arm, sa, pk, damp, osm);
    }
    AugmentedObjectTerms t{*osm.Lambda, *osm.mu, *osm.p};
    r.additive.Lambda += t.Lambda;
    r.additive.mu += t.mu;
    r.additive.p += t.p;
    r.arms.push_back(t);
  }
  r.lambda_error = relative(r.additive.Lambda, r.constrained.Lambda);
  r.mu_error = (r.additive.mu - r.constrained.mu).cwiseAbs().maxCoeff() /
               std::max({r.constrained.mu.cwiseAbs().maxCoeff(), r.constrained.Lambda.cwiseAbs().maxCoeff() * 1e-3, 1e-300});
  r.p_error = relative(r.additive.p, r.constrained.p);
  return r;
}

}  // namespace opspace
