#include <opspace/control/augmented_object_controller.hpp>
#include <opspace/io/detail/enum_names.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opspace/dynamics/augmented_object_model.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/dynamics/orientation_representation.hpp>

namespace opspace {

namespace {
constexpr detail::EnumName<ForceSplit> kSplitNames[] = {{ForceSplit::MinimumEffort, "minimum-effort"},
                                                        {ForceSplit::EqualSplit, "equal"}};
}  // namespace

const char* toString(ForceSplit s) { return detail::nameOf(kSplitNames, s); }

ForceSplit parseForceSplit(const std::string& text) { return detail::parseName(kSplitNames, text, "force split"); }

void AugmentedObjectGains::validate(size_t arms) const {
  for (const auto& [name, v] : {std::pair{"kp", kp}, std::pair{"kv", kv}, std::pair{"kd_null", kd_null}, std::pair{"tension_ki", tension_ki}})
    if (!std::isfinite(v) || v < 0)
      throw BadInput(std::string("augmented object: ") + name + " must be finite and >= 0, got " + std::to_string(v));
  for (const auto& p : squeeze) {
    if (p.i < 0 || p.j < 0 || p.i >= static_cast<int>(arms) || p.j >= static_cast<int>(arms) || p.i == p.j)
      throw BadInput("augmented object: squeeze pair (" + std::to_string(p.i + 1) + ", " + std::to_string(p.j + 1) +
                                  ") does not name two different arms of " + std::to_string(arms));
    if (!std::isfinite(p.tension)) throw BadInput("augmented object: non-finite squeeze tension");
  }
}

AugmentedObjectController::AugmentedObjectController(MultiArmSpec spec, MultiArmSystem system, TaskSelection task,
                                                     TaskTrajectory trajectory, AugmentedObjectGains gains)
    : spec_(std::move(spec)), system_(std::move(system)), task_(std::move(task)), trajectory_(std::move(trajectory)),
      gains_(std::move(gains)) {
  gains_.validate(spec_.arms.size());
  if (!trajectory_) throw BadInput("augmented object: no trajectory");
  for (size_t a = 0; a < gains_.squeeze.size(); ++a)
    for (size_t b = 0; b < a; ++b)
      if (std::minmax(gains_.squeeze[a].i, gains_.squeeze[a].j) == std::minmax(gains_.squeeze[b].i, gains_.squeeze[b].j))
        throw BadInput("augmented object: squeeze pair (" + std::to_string(gains_.squeeze[a].i + 1) + ", " +
                                    std::to_string(gains_.squeeze[a].j + 1) + ") is given twice");
  estimate_spec_ = spec_;
  integral_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(gains_.squeeze.size()));
}

void AugmentedObjectController::setEstimate(std::shared_ptr<const RobotModel> model, double object_mass_scale) {
  if (!(object_mass_scale > 0) || !std::isfinite(object_mass_scale))
    throw BadInput("augmented object: the object mass scale must be positive, got " + std::to_string(object_mass_scale));
  estimate_model_ = std::move(model);
  estimate_spec_ = spec_;
  estimate_spec_.object.mass = spec_.object.mass * object_mass_scale;
}

std::vector<Eigen::VectorXd> AugmentedObjectController::measuredGraspWrenches(const RobotModel& model,
                                                                              const SimTK::State& state) const {
  return graspWrenches(model, state, computeAugmentedObjectModel(model, state, spec_, system_, task_));
}

// m supplies the kinematics only (J_i at P, the coordinates): an estimate model has the same.
std::vector<Eigen::VectorXd> AugmentedObjectController::graspWrenches(const RobotModel& model, const SimTK::State& state,
                                                                      const AugmentedObjectModel& m) const {
  if (model.hasMimicJoints()) throw BadInput("augmented object: measured grasp wrenches need a model without mimic joints");
  JointSpaceDynamics d;
  computeJointSpaceDynamics(model, state, d);
  const Eigen::VectorXd qdd = model.qddot(state);
  Eigen::VectorXd tau(model.nv());  // the applied joint forces (Simbody speeds = independent speeds here)
  const SimTK::Vector& mobility = model.system().getMobilityForces(state, SimTK::Stage::Dynamics);
  for (Eigen::Index i = 0; i < tau.size(); ++i) tau(i) = mobility[static_cast<int>(i)];
  std::vector<Eigen::VectorXd> out;
  for (size_t k = 0; k < m.J.size(); ++k) {
    const std::vector<int>& idx = m.coordinates[k];
    const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
    Eigen::VectorXd rhs(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const int c = idx[static_cast<size_t>(i)];
      double Aq = 0;
      for (int j : idx) Aq += d.A(c, j) * qdd(j);
      rhs(i) = tau(c) - Aq - d.b(c) - d.g(c);
    }
    out.push_back(m.J[k].transpose().colPivHouseholderQr().solve(rhs));
  }
  return out;
}

struct AugmentedObjectController::StateCache {
  const RobotModel* model = nullptr;
  SimTK::State state;
};

AugmentedObjectController::~AugmentedObjectController() = default;

Eigen::VectorXd AugmentedObjectController::measuredGraspWrenchVector(const RobotModel& model, const SimTK::State& state) const {
  const std::vector<Eigen::VectorXd> w = measuredGraspWrenches(model, state);
  Eigen::Index size = 0;
  for (const auto& v : w) size += v.size();
  Eigen::VectorXd out(size);
  Eigen::Index at = 0;
  for (const auto& v : w) out.segment(at, v.size()) = v, at += v.size();
  return out;
}

void AugmentedObjectController::reset() {
  integral_.setZero();
  measured_once_ = false;
  e_norm_ = tension_cmd_ = tension_measured_ = effort_ = 0;
  x_desired_.setZero();
}

void AugmentedObjectController::servo(const ControllerContext& ctx, Eigen::VectorXd& tau) {
  // The estimate model (or the robot's own) at the measured q, qdot.
  const RobotModel& est = estimate_model_ ? *estimate_model_ : ctx.model;
  if (!state_ || state_->model != &est) state_ = std::make_unique<StateCache>(StateCache{&est, est.defaultState()});
  est.setState(state_->state, ctx.q, ctx.qdot);
  const AugmentedObjectModel m = computeAugmentedObjectModel(est, state_->state, estimate_spec_, system_, task_);
  if (m.singular_arm) throw std::runtime_error("augmented object: an arm is singular at its grasp");
  const TaskReference ref = trajectory_(ctx.t);
  x_desired_ = ref.position;
  Eigen::Matrix<double, 6, 1> e6, v6, a6;
  e6 << ref.position - m.p_P, rotationVectorError(ref.rotation, m.R_O);
  const Eigen::Index n = task_.size();
  Eigen::VectorXd F_star(n), e(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int r = task_.rows[static_cast<size_t>(i)];
    e(i) = e6(r);
    F_star(i) = ref.acceleration(r) + gains_.kv * (ref.velocity(r) - m.xdot(i)) + gains_.kp * e6(r);
  }
  e_norm_ = e.norm();
  const Eigen::VectorXd F_total = m.total.Lambda * F_star + m.total.mu + m.total.p;  // eq. 38
  // Internal forces: the tensions transmitted now (sensor), the integral correction, and the
  // commanded tensions t_c = t_d + I for the distribution.
  std::vector<SqueezePair> commanded = gains_.squeeze;
  tension_cmd_ = gains_.squeeze.empty() ? 0.0 : gains_.squeeze[0].tension;
  std::vector<Eigen::VectorXd> F;
  if (!commanded.empty()) {
    const VirtualLinkage linkage(m.grasp_points, m.p_P, task_);
    const Eigen::Index rows = task_.size(), arms = static_cast<Eigen::Index>(m.J.size());
    if (ctx.wrench.size() != rows * arms)
      throw BadInput("augmented object: regulating the squeeze needs the measured grasp wrenches (" + std::to_string(arms) +
                     " arms x " + std::to_string(rows) + " task rows, stacked) in the controller's wrench input; got " +
                     std::to_string(ctx.wrench.size()) + " values");
    std::vector<Eigen::VectorXd> grasp;
    for (Eigen::Index k = 0; k < arms; ++k) grasp.push_back(ctx.wrench.segment(k * rows, rows));
    const Eigen::VectorXd t = linkage.tensions(grasp);
    for (size_t k = 0; k < commanded.size(); ++k) {
      const double measured = t(static_cast<Eigen::Index>(linkage.member(commanded[k].i, commanded[k].j)));
      if (k == 0) tension_measured_ = measured;
      // The first tick reads the torques held before the controller started: nothing to correct.
      if (measured_once_) integral_(static_cast<Eigen::Index>(k)) += gains_.tension_ki * servoPeriod() * (commanded[k].tension - measured);
      commanded[k].tension += integral_(static_cast<Eigen::Index>(k));
    }
    measured_once_ = true;
    // The arms spend Lambda_i F* + mu_i + p_i on their own dynamics; what they transmit to the
    // object is F_i minus that, so the tensions are constrained on F_i - own_i.
    std::vector<Eigen::VectorXd> own;
    for (const auto& a : m.arms) own.push_back(a.Lambda * F_star + a.mu + a.p);
    const Eigen::VectorXd t_own = linkage.tensions(own);
    for (auto& c : commanded) c.tension += t_own(static_cast<Eigen::Index>(linkage.member(c.i, c.j)));
    if (gains_.split == ForceSplit::MinimumEffort) {
      F = minimumEffortDistribution(m.J, F_total, linkage, commanded);
    } else {
      F.assign(m.J.size(), F_total / static_cast<double>(m.J.size()));
      linkage.setTensions(F, commanded);
    }
  } else if (gains_.split == ForceSplit::MinimumEffort) {
    F = minimumEffortDistribution(m.J, F_total);
  } else {
    F.assign(m.J.size(), F_total / static_cast<double>(m.J.size()));
  }
  tau = Eigen::VectorXd::Zero(ctx.model.nv());
  effort_ = 0;
  for (size_t k = 0; k < F.size(); ++k) {
    Eigen::VectorXd gamma = m.J[k].transpose() * F[k];
    if (m.J[k].cols() > m.J[k].rows() && gains_.kd_null > 0) {  // a redundant arm: damp its self-motion
      const Eigen::MatrixXd& A = m.A[k];
      Eigen::VectorXd v(m.J[k].cols());
      for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = ctx.qdot(m.coordinates[k][static_cast<size_t>(i)]);
      const Eigen::MatrixXd Jbar = A.llt().solve(m.J[k].transpose()) * m.arms[k].Lambda;
      const Eigen::MatrixXd NT = Eigen::MatrixXd::Identity(v.size(), v.size()) - m.J[k].transpose() * Jbar.transpose();
      gamma += NT * (-A * (gains_.kd_null * v));
    }
    effort_ += gamma.squaredNorm();
    for (size_t i = 0; i < m.coordinates[k].size(); ++i) tau(m.coordinates[k][i]) = gamma(static_cast<Eigen::Index>(i));
  }
}

std::vector<std::string> AugmentedObjectController::diagnosticNames() const {
  return {"e_norm", "tension_command", "effort", "x_d", "y_d", "z_d", "tension_measured"};
}

Eigen::VectorXd AugmentedObjectController::diagnostics() const {
  Eigen::VectorXd d(7);
  d << e_norm_, tension_cmd_, effort_, x_desired_, tension_measured_;
  return d;
}

}  // namespace opspace
