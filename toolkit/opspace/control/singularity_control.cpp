#include <opspace/control/singularity_control.hpp>
#include <opspace/io/detail/enum_names.hpp>
#include <opspace/errors.hpp>
#include <opspace/compute.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opspace/control/task_hierarchy.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/dynamics/orientation_representation.hpp>
#include <opspace/dynamics/task_jacobian.hpp>

namespace opspace {

namespace {
constexpr detail::EnumName<SingularityStrategy> kStrategyNames[] = {
    {SingularityStrategy::Consistent, "consistent"}, {SingularityStrategy::Naive, "naive"},
    {SingularityStrategy::DampedLeastSquares, "dls"}, {SingularityStrategy::Truncation, "truncation"}};
constexpr detail::EnumName<SingularityCommand> kCommandNames[] = {
    {SingularityCommand::Cross, "cross"}, {SingularityCommand::Approach, "approach"}, {SingularityCommand::StayOut, "stay-out"}};
}  // namespace

const char* toString(SingularityStrategy s) { return detail::nameOf(kStrategyNames, s); }

SingularityStrategy parseSingularityStrategy(const std::string& text) {
  return detail::parseName(kStrategyNames, text, "singularity strategy");
}

const char* toString(SingularityCommand c) { return detail::nameOf(kCommandNames, c); }

SingularityCommand parseSingularityCommand(const std::string& text) {
  return detail::parseName(kCommandNames, text, "singularity command");
}

void SingularityControlOptions::validate() const {
  for (const auto& [name, v] : {std::pair{"eta", eta}, std::pair{"kp_s", kp_s}, std::pair{"kv_s", kv_s},
                                std::pair{"s_damping", s_damping}, std::pair{"damping", damping},
                                std::pair{"truncation", truncation}, std::pair{"kv", kv}, std::pair{"min_rate", min_rate}})
    if (!std::isfinite(v) || !(v > 0))
      throw BadInput(std::string("singularity control: ") + name + " must be finite and > 0, got " +
                                  std::to_string(v));
  for (const auto& [name, v] : {std::pair{"band", band}, std::pair{"rate", rate}, std::pair{"kp", kp},
                                std::pair{"kp_posture", kp_posture}, std::pair{"kd_posture", kd_posture}})
    if (!std::isfinite(v) || v < 0)
      throw BadInput(std::string("singularity control: ") + name + " must be finite and >= 0, got " +
                                  std::to_string(v));
  if (rate_sign < -1 || rate_sign > 1) throw BadInput("singularity control: rate_sign must be -1, 0 or 1");
}

SingularityController::SingularityController(OperationalPoint point, TaskTrajectory trajectory,
                                             SingularityControlOptions options)
    : point_(std::move(point)), trajectory_(std::move(trajectory)), options_(std::move(options)) {
  options_.validate();
  if (!trajectory_) throw BadInput("singularity control: no trajectory");
  if (!point_.R_BT.isIdentity(0.0)) throw BadInput("singularity control: the task frame must be the base frame");
  if (!options_.singularities)
    throw BadInput("singularity control: no singularity factors given (options.singularities: a closed form, or "
                   "NumericSingularityModel for any robot)");
  const std::vector<std::string> names = options_.singularities->factorNames();
  if (std::find(names.begin(), names.end(), options_.factor) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw BadInput("singularity control: robot '" + options_.singularities->robot() + "' has no singularity factor '" +
                   options_.factor + "' (" + (list.empty() ? "it has none" : "it has " + list) + ")");
  }
  if (!options_.singularities->appliesTo(point_))
    throw BadInput("singularity control: the singularity factors of " + options_.singularities->robot() +
                   " do not describe this operational point's task (they are for the " + options_.singularities->task() + ")");
  if (options_.factor == NumericSingularityModel::kFactor && options_.latch_pair)
    numeric_ = numericPart(*options_.singularities);
}

double SingularityController::blendWeight(double abs_s) const {
  const double eta_out = options_.eta * (1.0 + options_.band);
  if (abs_s <= options_.eta) return 1.0;
  if (abs_s >= eta_out) return 0.0;
  const double x = (eta_out - abs_s) / (eta_out - options_.eta);  // 1 at eta, 0 at eta_out
  return x * x * (3.0 - 2.0 * x);
}


void SingularityController::reset() {
  if (posture_from_first_tick_) q_posture_.reset(), posture_from_first_tick_ = false;
  in_region_ = inside_ = false;
  first_tick_ = true;
  entry_sign_ = 1.0, entry_rate_ = 0.0, entry_rate_sign_ = 1.0;
  s_ = sdot_ = w_ = last_w_ = sigma_min_ = 0;
  e_norm_ = e_along_ = e_perp_ = 0;
  peak_tau_ = peak_step_ = peak_transition_step_ = peak_perp_error_ = 0;
  last_tau_.resize(0);
  last_factors_.reset();
  latched_u_.resize(0), latched_v_.resize(0);
  x_desired_.setZero();
  events_.clear();
}

void SingularityController::servo(const ControllerContext& ctx, Eigen::VectorXd& tau) {
  if (ctx.q.size() != ctx.qdot.size()) throw BadInput("singularity control: needs nq == nv");
  if (!q_posture_) q_posture_ = ctx.q, posture_from_first_tick_ = true;
  // A, b, g and the task kinematics at the measured q, qdot (the Model's route: the kernel).
  const Model& model = model_source_.bind(ctx.model, point_);
  compute(model, model_source_.data(), ctx.q, ctx.qdot);
  const JointSpaceDynamics& dyn = model_source_.data().result(0).joint;
  const TaskKinematics& tk = model_source_.data().result(0).task;
  const auto& rows = point_.task.rows;
  const Eigen::Index m = static_cast<Eigen::Index>(rows.size());

  // The task servo F* (selected rows of the 6-D one).
  const TaskReference ref = trajectory_(ctx.t);
  x_desired_ = ref.position;
  Eigen::Matrix<double, 6, 1> e6;
  e6.head<3>() = ref.position - tk.p_BP;
  e6.tail<3>() = rotationVectorError(ref.rotation, tk.R_BL);
  const Eigen::Matrix<double, 6, 1> v6 = tk.J_o * ctx.qdot;
  const Eigen::Matrix<double, 6, 1> F6 = ref.acceleration + options_.kv * (ref.velocity - v6) + options_.kp * e6;
  Eigen::VectorXd F_star(m), e(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    F_star(i) = F6(rows[static_cast<size_t>(i)]);
    e(i) = e6(rows[static_cast<size_t>(i)]);
  }

  // The singular direction (same for every strategy, for the diagnostics).
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(tk.J, Eigen::ComputeFullU);
  const Eigen::MatrixXd U_perp = svd.matrixU().leftCols(m - 1);
  const Eigen::VectorXd u = svd.matrixU().col(m - 1);
  sigma_min_ = svd.singularValues()(m - 1);
  e_norm_ = e.norm();
  e_along_ = std::abs(u.dot(e));
  e_perp_ = (U_perp.transpose() * e).norm();
  peak_perp_error_ = std::max(peak_perp_error_, e_perp_);

  // The factor s(q), continued from the last tick, its gradient and Jdot_s qdot =
  // qdot^T (d grad s / dq) qdot (central differences of the analytic gradient along qdot).
  const SingularityModel& sm = *options_.singularities;
  SingularityFactors here = last_factors_ ? sm.follow(ctx.q, options_.eta, *last_factors_) : sm.evaluate(ctx.q, options_.eta);
  auto pick = [&](const SingularityFactors& all) -> const SingularityFactor& {
    for (const SingularityFactor& x : all.factors)
      if (x.name == options_.factor) return x;
    throw BadInput("singularity control: the factors lost '" + options_.factor + "'");
  };
  // sigma_min inside the blended region: on the singular pair latched at the entry, s = u^T J v
  // (a smooth function of q; sigma_min itself is a cone at a singular set of codimension two).
  const bool latched = numeric_ && latched_u_.size() > 0;
  auto factorAt = [&](const Eigen::VectorXd& q) {
    return latched ? numeric_->latched(q, latched_u_, latched_v_, options_.eta) : pick(sm.follow(q, options_.eta, here));
  };
  const SingularityFactor f = latched ? factorAt(ctx.q) : pick(here);
  s_ = f.value;
  sdot_ = f.gradient.dot(ctx.qdot);
  const double qdot_norm = ctx.qdot.norm();
  double Jsdot_qdot = 0.0;
  if (qdot_norm > 0) {
    const double h = 1e-5 / std::max(1.0, qdot_norm);
    const Eigen::VectorXd gp = factorAt(ctx.q + h * ctx.qdot).gradient;
    const Eigen::VectorXd gm = factorAt(ctx.q - h * ctx.qdot).gradient;
    Jsdot_qdot = (gp - gm).dot(ctx.qdot) / (2.0 * h);
  }
  const Eigen::VectorXd here_u = here.u, here_v = here.v;
  double followed_value = s_;
  for (const SingularityFactor& x : here.factors)
    if (x.name == options_.factor) followed_value = x.value;
  last_factors_ = std::move(here);

  // Neighbourhood events (eq. 28).
  const bool inside = std::abs(s_) <= options_.eta;
  if (!first_tick_ && inside != inside_) events_.push_back({ctx.t, inside, s_});
  inside_ = inside;

  const bool consistent = options_.strategy == SingularityStrategy::Consistent;
  w_ = consistent ? blendWeight(std::abs(s_)) : 0.0;
  if (w_ > 0 && !in_region_) {  // entering the blended region: latch the crossing command
    entry_sign_ = s_ >= 0 ? 1.0 : -1.0;
    entry_rate_ = std::max(std::abs(sdot_), options_.min_rate);
    entry_rate_sign_ = sdot_ >= 0 ? 1.0 : -1.0;
  }
  in_region_ = w_ > 0;
  if (numeric_) {  // latch sigma_min's pair in the region; release it once sigma_min is beyond too
    if (in_region_ && latched_u_.size() == 0) latched_u_ = here_u, latched_v_ = here_v;
    if (!in_region_ && std::abs(followed_value) >= options_.eta * (1.0 + options_.band))
      latched_u_.resize(0), latched_v_.resize(0);
  }

  // The posture task, as joint torques projected below the task levels: Gamma_0 = A qddot*_0 + b + g.
  const Eigen::VectorXd gamma0 =
      dyn.A * (options_.kp_posture * (*q_posture_ - ctx.q) - options_.kd_posture * ctx.qdot) + dyn.b + dyn.g;
  Eigen::VectorXd tau_out = Eigen::VectorXd::Zero(ctx.model.nv()), tau_in = tau_out;
  if (w_ < 1.0) {
    // The thresholds are absolute; the hierarchy takes them relative to l_max(Lambda^-1).
    const Eigen::MatrixXd Linv = tk.J * dyn.A.llt().solve(tk.J.transpose());
    const double l_max = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (Linv + Linv.transpose()),
                                                                        Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
    HierarchyLevel task{"task", tk.J, tk.Jdot_qdot, F_star, RegularizedInverse::truncate()};
    switch (options_.strategy) {
      case SingularityStrategy::Naive: task.inverse = RegularizedInverse::exact(); break;
      case SingularityStrategy::DampedLeastSquares:
        task.inverse = RegularizedInverse::damp(options_.damping / l_max);
        break;
      case SingularityStrategy::Truncation: task.inverse = RegularizedInverse::truncate(options_.truncation / l_max); break;
      case SingularityStrategy::Consistent: task.inverse = RegularizedInverse::exact(); break;  // exact
    }
    const HierarchyResult h = composeHierarchy(dyn, {task});
    tau_out = h.tau + h.N.transpose() * gamma0;
  }
  if (w_ > 0.0) {
    double sddot_star = 0.0;
    switch (options_.command) {
      case SingularityCommand::Cross: {
        const double sign = options_.rate_sign != 0 ? static_cast<double>(options_.rate_sign) : entry_rate_sign_;
        const double rate = options_.rate > 0 ? options_.rate : entry_rate_;
        sddot_star = options_.kv_s * (sign * rate - sdot_);
        break;
      }
      case SingularityCommand::Approach: sddot_star = -options_.kp_s * s_ - options_.kv_s * sdot_; break;
      case SingularityCommand::StayOut:
        sddot_star = options_.kp_s * (entry_sign_ * options_.eta * (1.0 + options_.band) - s_) - options_.kv_s * sdot_;
        break;
    }
    const HierarchyLevel perp{"perpendicular", U_perp.transpose() * tk.J, U_perp.transpose() * tk.Jdot_qdot,
                              U_perp.transpose() * F_star, RegularizedInverse::truncate()};
    const HierarchyLevel s_task{"s", f.gradient.transpose(), Eigen::VectorXd::Constant(1, Jsdot_qdot),
                                Eigen::VectorXd::Constant(1, sddot_star), RegularizedInverse::damp(options_.s_damping)};
    const HierarchyResult h = composeHierarchy(dyn, {perp, s_task});
    tau_in = h.tau + h.N.transpose() * gamma0;
  }
  tau = w_ * tau_in + (1.0 - w_) * tau_out;

  // Running figures of merit.
  if (tau.allFinite()) {
    peak_tau_ = std::max(peak_tau_, tau.cwiseAbs().maxCoeff());
    if (!first_tick_ && last_tau_.size() == tau.size()) {
      const double step = (tau - last_tau_).cwiseAbs().maxCoeff();
      peak_step_ = std::max(peak_step_, step);
      if (w_ != last_w_) peak_transition_step_ = std::max(peak_transition_step_, step);
    }
  }
  last_tau_ = tau;
  last_w_ = w_;
  first_tick_ = false;
}

std::vector<std::string> SingularityController::diagnosticNames() const {
  return {"s", "s_dot", "w", "inside", "e_norm", "e_singular", "e_perpendicular", "sigma_min",
          "peak_torque", "peak_torque_step", "x_d", "y_d", "z_d"};
}

Eigen::VectorXd SingularityController::diagnostics() const {
  Eigen::VectorXd d(13);
  d << s_, sdot_, w_, inside_ ? 1.0 : 0.0, e_norm_, e_along_, e_perp_, sigma_min_, peak_tau_, peak_step_, x_desired_;
  return d;
}

}  // namespace opspace
