#include <opspace/control/operational_space_controller.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opspace/dynamics/orientation_representation.hpp>
#include <opspace/dynamics/operational_space_kernel.hpp>
#include <opspace/dynamics/task_jacobian.hpp>

namespace opspace {

TaskTrajectory circleTrajectory(const Eigen::Vector3d& center, const Eigen::Vector3d& axis_in,
                                const Eigen::Vector3d& start_direction, double radius, double period,
                                const Eigen::Matrix3d& R0, double amplitude, double ramp) {
  if (!(period > 0) || !(radius >= 0)) throw BadInput("circle trajectory: period > 0 and radius >= 0 needed");
  if (!(ramp >= 0) || !std::isfinite(ramp)) throw BadInput("circle trajectory: ramp must be finite and >= 0");
  const Eigen::Vector3d axis = axis_in.normalized();
  Eigen::Vector3d u = start_direction - start_direction.dot(axis) * axis;
  if (u.norm() < 1e-9) throw BadInput("circle trajectory: the start direction is along the axis");
  u.normalize();
  const Eigen::Vector3d w = axis.cross(u);
  const double rate = 2.0 * M_PI / period;
  return [=](double t) {
    // The phase and its first two derivatives (the minimum-jerk rate ramp, then constant rate).
    double phi = rate * t, phi_d = rate, phi_dd = 0.0;
    if (ramp > 0) {
      if (t <= 0) {
        phi = phi_d = 0.0;
      } else if (t < ramp) {
        const double s = t / ramp;
        phi = rate * ramp * s * s * s * s * (2.5 - 3.0 * s + s * s);       // rate * integral of sigma
        phi_d = rate * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);        // rate * sigma
        phi_dd = rate / ramp * 30.0 * s * s * (1.0 - 2.0 * s + s * s);     // rate * sigma' / ramp
      } else {
        phi = rate * (t - 0.5 * ramp);
      }
    }
    const double c = std::cos(phi), s = std::sin(phi);
    const Eigen::Vector3d radial = c * u + s * w, tangent = -s * u + c * w;
    TaskReference ref;
    ref.position = center + radius * radial;
    ref.velocity.head<3>() = radius * phi_d * tangent;
    ref.acceleration.head<3>() = radius * (phi_dd * tangent - phi_d * phi_d * radial);
    ref.rotation = Eigen::AngleAxisd(amplitude * s, axis).toRotationMatrix() * R0;
    ref.velocity.tail<3>() = axis * amplitude * c * phi_d;
    ref.acceleration.tail<3>() = axis * amplitude * (c * phi_dd - s * phi_d * phi_d);
    return ref;
  };
}

TaskTrajectory lineTrajectory(const Eigen::Vector3d& p0, const Eigen::Matrix3d& R0, const Eigen::Vector3d& p1,
                              const Eigen::Matrix3d& R1, double t_start, double duration, bool back_and_forth,
                              double dwell) {
  if (!(duration > 0) || !(dwell >= 0) || !std::isfinite(t_start) || !std::isfinite(duration) || !std::isfinite(dwell))
    throw BadInput("line trajectory: need a finite start, duration > 0 and dwell >= 0");
  if (!p0.allFinite() || !p1.allFinite() || !R0.allFinite() || !R1.allFinite())
    throw BadInput("line trajectory: non-finite pose");
  const Eigen::AngleAxisd turn(R1 * R0.transpose());
  const Eigen::Vector3d phi = turn.angle() * turn.axis();  // base frame
  const Eigen::Vector3d dp = p1 - p0;
  return [=](double t) {
    // Phase: forward over [t_start, t_start + T], then (optionally) dwell and back.
    double tau = 0.0, sign = 1.0;
    const double t_back = t_start + duration + dwell;
    if (back_and_forth && t >= t_back) {
      tau = 1.0 - std::min(1.0, (t - t_back) / duration);
      sign = -1.0;
    } else {
      tau = std::clamp((t - t_start) / duration, 0.0, 1.0);
    }
    const bool moving = tau > 0.0 && tau < 1.0;
    const double s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    const double sd = moving ? sign * 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / duration : 0.0;
    const double sdd = moving ? 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (duration * duration) : 0.0;
    TaskReference ref;
    ref.position = p0 + s * dp;
    ref.velocity.head<3>() = sd * dp;
    ref.acceleration.head<3>() = sdd * dp;
    ref.rotation = Eigen::AngleAxisd(s * turn.angle(), turn.axis()).toRotationMatrix() * R0;
    ref.velocity.tail<3>() = sd * phi;
    ref.acceleration.tail<3>() = sdd * phi;
    return ref;
  };
}

TaskTrajectory holdTrajectory(const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation) {
  return [=](double) {
    TaskReference ref;
    ref.position = position;
    ref.rotation = rotation;
    return ref;
  };
}

Eigen::VectorXd jointLimitTorque(const RobotModel& model, const Eigen::VectorXd& q, double k, double margin) {
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.nv());
  if (k <= 0 || model.nq() != model.nv()) return tau;
  const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    if (std::isfinite(lo(j)) && q(j) - lo(j) < margin) tau(j) += k * (margin - (q(j) - lo(j)));  // push up
    if (std::isfinite(hi(j)) && hi(j) - q(j) < margin) tau(j) -= k * (margin - (hi(j) - q(j)));  // push down
  }
  return tau;
}

void OperationalSpaceGains::validate() const {
  for (const auto& [name, v] : {std::pair{"kp", kp}, std::pair{"kv", kv}, std::pair{"kf", kf}, std::pair{"ki", ki},
                                std::pair{"kvf", kvf}, std::pair{"integral_limit", integral_limit},
                                std::pair{"kp_posture", kp_posture}, std::pair{"kd_posture", kd_posture},
                                std::pair{"k_limit", k_limit}, std::pair{"limit_margin", limit_margin}})
    if (!std::isfinite(v) || v < 0)
      throw BadInput(std::string("operational-space gain ") + name + " must be finite and >= 0, got " +
                                  std::to_string(v));
}

OperationalSpaceController::OperationalSpaceController(OperationalPoint point, TaskTrajectory trajectory,
                                                       const OperationalSpaceGains& gains, GeneralizedSelection selection,
                                                       Eigen::Matrix<double, 6, 1> F_desired,
                                                       NullSpaceInverse null_space)
    : point_(std::move(point)), trajectory_(std::move(trajectory)), gains_(gains), selection_(selection),
      F_desired_(F_desired), null_space_(null_space) {
  gains_.validate();
  if (point_.task.size() != 6) throw BadInput("operational-space controller: the task must be full (6-D)");
  if (!point_.R_BT.isIdentity(0.0)) throw BadInput("operational-space controller: the task frame must be the base frame");
  if (!F_desired_.allFinite()) throw BadInput("operational-space controller: non-finite desired force");
  if (!trajectory_) throw BadInput("operational-space controller: no trajectory");
}

void OperationalSpaceController::updateParameters(const ControllerContext& ctx) {
  OperationalSpaceOptions options;
  options.inverse = RegularizedInverse::damp(1e-3);  // never NaN near a singularity
  // The estimate model at the measured q, qdot (same coordinates), else the simulated robot at
  // its own state.
  const Model& model = model_source_.bind(estimate_model_ ? *estimate_model_ : ctx.model, point_);
  factored_ = parameterPeriod() > 0 && gains_.decoupled && gains_.factor_velocity_terms;
  if (factored_) factorVelocityTerms(model, ctx.q, options);
  compute(model, model_source_.data(), ctx.q, ctx.qdot, options);
  const OperationalSpaceModel& osm = model_source_.data().result(0);
  if (gains_.decoupled || !frozen_) estimate_.Lambda = *osm.Lambda;
  frozen_ = true;
  estimate_.mu = gains_.decoupled ? Eigen::Matrix<double, 6, 1>(*osm.mu) : Eigen::Matrix<double, 6, 1>::Zero();
  estimate_.p = *osm.p;
  // J# = Jbar: the model's own N^T (regularised like its Lambda); any other inverse is built here.
  N_T_ = null_space_.isJbar() ? *osm.N_T : nullSpaceProjector(osm.task.J, osm.joint.A, null_space_);
  have_parameters_ = true;
}

struct OperationalSpaceController::KernelCoefficients {
  std::unique_ptr<KernelWorkspace<kKernelSmallDof>> ws_small;
  std::unique_ptr<ServoCoefficients<kKernelSmallDof>> c_small;
  std::unique_ptr<KernelWorkspace<kKernelLargeDof>> ws_large;
  std::unique_ptr<ServoCoefficients<kKernelLargeDof>> c_large;
  const OperationalSpaceKernel* prepared = nullptr;  ///< the kernel the workspace was prepared for
};

void OperationalSpaceController::factorVelocityTerms(const Model& model, const Eigen::VectorXd& q, const OperationalSpaceOptions& options) {
  const Eigen::Index n = model.nv();
  if (model.route() == ModelRoute::Kernel && model.kernel(0).taskSize() == 6) {
    // The kernel's slow layer: the same Pi from velocity passes at one pose, no allocation after
    // the first call. Where it finds the point singular it leaves Pi empty: polarize instead (the
    // controller's regularised model gives mu there).
    const OperationalSpaceKernel& kernel = model.kernel(0);
    if (!kernel_coefficients_) kernel_coefficients_ = std::make_shared<KernelCoefficients>();
    KernelCoefficients& k = *kernel_coefficients_;
    auto run = [&](auto& ws, auto& c) {
      if (k.prepared != &kernel) kernel.prepare(*ws, options.relative_tolerance), k.prepared = &kernel;
      kernel.updateCoefficients(q, *ws, *c);
      if (c->singular) return false;
      Pi_ = c->Pi;
      return true;
    };
    bool done = false;
    if (kernel.dof() <= kKernelSmallDof) {
      if (!k.ws_small) k.ws_small = std::make_unique<KernelWorkspace<kKernelSmallDof>>(), k.c_small = std::make_unique<ServoCoefficients<kKernelSmallDof>>(), k.prepared = nullptr;
      done = run(k.ws_small, k.c_small);
    } else if (kernel.dof() <= kKernelLargeDof) {
      if (!k.ws_large) k.ws_large = std::make_unique<KernelWorkspace<kKernelLargeDof>>(), k.c_large = std::make_unique<ServoCoefficients<kKernelLargeDof>>(), k.prepared = nullptr;
      done = run(k.ws_large, k.c_large);
    }
    if (done) return;
  }
  // mu(q, qdot) is a quadratic form in qdot: Pi_ii = mu(e_i), Pi_ij = mu(e_i + e_j) - Pi_ii - Pi_jj
  // (column j (j + 1) / 2 + i for i <= j), each at this q.
  Pi_.setZero(6, n * (n + 1) / 2);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
  auto mu_at = [&]() -> Eigen::Matrix<double, 6, 1> {
    compute(model, model_source_.data(), q, e, options);
    return *model_source_.data().result(0).mu;
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    e(i) = 1;
    Pi_.col(i * (i + 1) / 2 + i) = mu_at();
    e(i) = 0;
  }
  for (Eigen::Index j = 1; j < n; ++j)
    for (Eigen::Index i = 0; i < j; ++i) {
      e(i) = 1, e(j) = 1;
      Pi_.col(j * (j + 1) / 2 + i) = mu_at() - Pi_.col(i * (i + 1) / 2 + i) - Pi_.col(j * (j + 1) / 2 + j);
      e(i) = 0, e(j) = 0;
    }
}

void OperationalSpaceController::servo(const ControllerContext& ctx, Eigen::VectorXd& tau) {
  const bool single_rate = !have_parameters_ || parameterPeriod() == 0.0;
  if (single_rate) updateParameters(ctx);
  if (factored_ && !single_rate) {  // the paper's two-rate split: mu from the held Pi and this qdot
    qq_.resize(Pi_.cols());
    for (Eigen::Index j = 0, k = 0; j < ctx.qdot.size(); ++j)
      for (Eigen::Index i = 0; i <= j; ++i) qq_(k++) = ctx.qdot(i) * ctx.qdot(j);
    estimate_.mu.noalias() = Pi_ * qq_;
  }
  if (!q_posture_) q_posture_ = ctx.q, posture_from_first_tick_ = true;
  // The task kinematics of the measured robot (not of the estimate) at the measured q, qdot.
  // The slow layer has just computed them for this robot at this q, qdot when it ran in this tick
  // on the measured robot itself (no estimate model): no second pass.
  const TaskKinematics* measured_tk = nullptr;
  if (single_rate && !estimate_model_) {
    measured_tk = &model_source_.data().result(0).task;
  } else {
    const Model& measured = servo_source_.bind(ctx.model, point_);
    compute(measured, servo_source_.data(), ctx.q, ctx.qdot);
    measured_tk = &servo_source_.data().result(0).task;
  }
  const TaskKinematics& tk = *measured_tk;
  const TaskReference ref = trajectory_(ctx.t);
  const Eigen::Matrix<double, 6, 1> theta = tk.J * ctx.qdot;
  error_.head<3>() = ref.position - tk.p_BP;
  error_.tail<3>() = rotationVectorError(ref.rotation, tk.R_BL);
  const Eigen::Matrix<double, 6, 1> F_motion_star = ref.acceleration + gains_.kv * (ref.velocity - theta) + gains_.kp * error_;
  // Force servo, in the force directions (Omega_bar projects it in the composition).
  Eigen::Matrix<double, 6, 1> F_sensed = Eigen::Matrix<double, 6, 1>::Zero();
  if (ctx.wrench.size() == 6) F_sensed = -ctx.wrench;
  const double dt = std::max(0.0, ctx.t - last_t_);
  last_t_ = ctx.t;
  const Eigen::Matrix<double, 6, 1> F_desired = force_profile_ ? force_profile_(ctx.t) : F_desired_;
  if (!F_desired.allFinite()) throw BadInput("operational-space controller: non-finite desired force");
  const Eigen::Matrix<double, 6, 1> force_error = selection_.omegaBar() * (F_desired - F_sensed);
  force_error_norm_ = force_error.norm();
  x_desired_ = ref.position;
  integral_ = (integral_ + dt * force_error).cwiseMax(-gains_.integral_limit).cwiseMin(gains_.integral_limit);
  const Eigen::Matrix<double, 6, 1> F_force_star = gains_.kf * force_error + gains_.ki * integral_ - gains_.kvf * theta;
  const Eigen::Matrix<double, 6, 1> F = composeMotionForce(estimate_, selection_, F_motion_star, F_force_star, F_desired);
  tau = tk.J.transpose() * F;
  null_torque_ = Eigen::VectorXd::Zero(ctx.model.nv());
  if ((gains_.kp_posture > 0 || gains_.kd_posture > 0 || gains_.k_limit > 0) && ctx.q.size() == ctx.qdot.size()) {
    const Eigen::VectorXd gamma0 = gains_.kp_posture * (*q_posture_ - ctx.q) - gains_.kd_posture * ctx.qdot +
                                   jointLimitTorque(ctx.model, ctx.q, gains_.k_limit, gains_.limit_margin);
    null_torque_ = N_T_ * gamma0;
    tau += null_torque_;
  }
}

void OperationalSpaceController::reset() {
  frozen_ = false;
  factored_ = false;
  have_parameters_ = false;
  if (posture_from_first_tick_) q_posture_.reset(), posture_from_first_tick_ = false;
  integral_.setZero();
  last_t_ = 0;
  error_.setZero();
  null_torque_.resize(0);
  force_error_norm_ = 0;
}

void OperationalSpaceController::setModelRoute(ModelRoute route) {
  model_source_.setRoute(route);
  servo_source_.setRoute(route);
}

std::vector<std::string> OperationalSpaceController::diagnosticNames() const {
  return {"e_x", "e_y", "e_z", "e_rx", "e_ry", "e_rz", "force_error", "null_space_torque", "x_d", "y_d", "z_d"};
}

Eigen::VectorXd OperationalSpaceController::diagnostics() const {
  Eigen::VectorXd d(11);
  d << error_, force_error_norm_, null_torque_.size() ? null_torque_.norm() : 0.0, x_desired_;
  return d;
}

}  // namespace opspace
