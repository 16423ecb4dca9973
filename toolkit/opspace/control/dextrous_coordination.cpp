#include <opspace/control/dextrous_coordination.hpp>
#include <opspace/errors.hpp>

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

#include <opspace/control/task_hierarchy.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/dynamics/orientation_representation.hpp>

namespace opspace {

void DextrousGains::validate() const {
  for (const auto& [name, v] : {std::pair{"kp", kp}, std::pair{"kv", kv}, std::pair{"k_dextrous", k_dextrous},
                                std::pair{"k_limit", k_limit}, std::pair{"kd_null", kd_null}})
    if (!std::isfinite(v) || v < 0)
      throw BadInput(std::string("dextrous coordination: ") + name + " must be finite and >= 0, got " +
                                  std::to_string(v));
  if (!std::isfinite(limit_margin) || !(limit_margin > 0))
    throw BadInput("dextrous coordination: limit_margin must be finite and > 0");
  for (double v : target)
    if (!std::isfinite(v)) throw BadInput("dextrous coordination: target must be finite");
}

DextrousCoordinationController::DextrousCoordinationController(OperationalPoint point, TaskTrajectory trajectory,
                                                               std::vector<int> mini, const DextrousGains& gains)
    : point_(std::move(point)), trajectory_(std::move(trajectory)), mini_(std::move(mini)), gains_(gains) {
  gains_.validate();
  if (!trajectory_) throw BadInput("dextrous coordination: no trajectory");
  if (mini_.empty()) throw BadInput("dextrous coordination: no mini coordinates");
  if (!gains_.target.empty() && gains_.target.size() != mini_.size())
    throw BadInput("dextrous coordination: target has " + std::to_string(gains_.target.size()) + " values for " +
                   std::to_string(mini_.size()) + " mini coordinates");
  if (!point_.R_BT.isIdentity(0.0)) throw BadInput("dextrous coordination: the task frame must be the base frame");
}

Eigen::VectorXd DextrousCoordinationController::posture(const RobotModel& model) const {
  const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
  Eigen::VectorXd q_star = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mini_.size()));
  for (size_t a = 0; a < mini_.size(); ++a) {
    const int i = mini_[a];
    if (i < 0 || i >= lo.size()) throw BadInput("dextrous coordination: mini coordinate index out of range");
    if (!std::isfinite(lo(i)) || !std::isfinite(hi(i)))
      throw BadInput("dextrous coordination: mini joint '" + model.coordinateNames()[static_cast<size_t>(i)] +
                     "' has no finite limits (eq. 30 needs its range)");
    q_star(static_cast<Eigen::Index>(a)) = gains_.target.empty() ? 0.5 * (lo(i) + hi(i)) : gains_.target[a];
  }
  return q_star;
}

Eigen::VectorXd DextrousCoordinationController::dextrousTorque(const RobotModel& model, const Eigen::VectorXd& q) const {
  const Eigen::VectorXd q_star = posture(model);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(q.size());
  for (size_t a = 0; a < mini_.size(); ++a) {
    const int i = mini_[a];
    if (i >= q.size()) throw BadInput("dextrous coordination: mini coordinate index out of range");
    tau(i) = -2.0 * gains_.k_dextrous * (q(i) - q_star(static_cast<Eigen::Index>(a)));
  }
  return tau;
}

void DextrousCoordinationController::servo(const ControllerContext& ctx, Eigen::VectorXd& tau) {
  if (ctx.q.size() != ctx.qdot.size()) throw BadInput("dextrous coordination: needs nq == nv");
  // The exact model; only at a (numerically) singular configuration the truncated one, which
  // stays finite. (A damping relative to the largest eigenvalue would distort the light
  // directions of these systems, whose Lambda^-1 spans several decades.)
  OperationalSpaceOptions options;
  const Model& model = model_source_.bind(ctx.model, point_);
  compute(model, model_source_.data(), ctx.q, ctx.qdot, options);
  if (model_source_.data().result(0).singular) {
    options.inverse = RegularizedInverse::truncate();
    compute(model, model_source_.data(), ctx.q, ctx.qdot, options);
  }
  const OperationalSpaceModel& osm = model_source_.data().result(0);
  const auto& rows = point_.task.rows;
  const Eigen::Index m = static_cast<Eigen::Index>(rows.size());
  const TaskReference ref = trajectory_(ctx.t);
  x_desired_ = ref.position;
  Eigen::Matrix<double, 6, 1> e6;
  e6.head<3>() = ref.position - osm.task.p_BP;
  e6.tail<3>() = rotationVectorError(ref.rotation, osm.task.R_BL);
  const Eigen::Matrix<double, 6, 1> F6 =
      ref.acceleration + gains_.kv * (ref.velocity - osm.task.J_o * ctx.qdot) + gains_.kp * e6;
  Eigen::VectorXd F_star(m), e(m), v_d(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const int r = rows[static_cast<size_t>(i)];
    F_star(i) = F6(r);
    e(i) = e6(r);
    v_d(i) = ref.velocity(r);
  }
  const Eigen::VectorXd F = *osm.Lambda * F_star + *osm.mu + *osm.p;
  const Eigen::VectorXd dextrous = dextrousTorque(ctx.model, ctx.q);
  const Eigen::VectorXd gamma0 = dextrous + jointLimitTorque(ctx.model, ctx.q, gains_.k_limit, gains_.limit_margin) -
                                 osm.joint.A * (gains_.kd_null * ctx.qdot);
  const Eigen::VectorXd task_torque = osm.task.J.transpose() * F;
  // Without coordination (k_d = 0, k_limit = 0) both modes are the plain redundant controller
  // with the damped self-motion.
  const bool coordinated = gains_.k_dextrous > 0 || gains_.k_limit > 0;
  if (gains_.coordination == DextrousCoordination::Potential || !coordinated) {
    null_torque_ = *osm.N_T * (osm.joint.g + gamma0);
  } else {
    // Levels 2 and 3 below the task (task_hierarchy.hpp); level 1 is the task as above.
    const Eigen::Index n = ctx.q.size(), k = static_cast<Eigen::Index>(mini_.size());
    const Eigen::VectorXd limits = jointLimitTorque(ctx.model, ctx.q, gains_.k_limit, gains_.limit_margin);
    const Eigen::VectorXd q_star = posture(ctx.model);
    HierarchyLevel task{"task", osm.task.J, osm.task.Jdot_qdot, F_star, RegularizedInverse::truncate()};
    HierarchyLevel mini{"mini posture", Eigen::MatrixXd::Zero(k, n), Eigen::VectorXd::Zero(k), Eigen::VectorXd(k),
                        RegularizedInverse::truncate()};
    for (Eigen::Index a = 0; a < k; ++a) {
      const int i = mini_[static_cast<size_t>(a)];
      mini.J(a, i) = 1.0;
      mini.xddot_star(a) = -2.0 * gains_.k_dextrous * (ctx.q(i) - q_star(a)) - gains_.kd_null * ctx.qdot(i) + limits(i);
    }
    HierarchyLevel damping{"self-motion damping", Eigen::MatrixXd::Identity(n, n), Eigen::VectorXd::Zero(n),
                           limits - gains_.kd_null * ctx.qdot, RegularizedInverse::truncate()};
    const HierarchyResult h = composeHierarchy(osm.joint, {task, mini, damping});
    // The levels below the task act through N^T alone (each J_{i|p}^T = N^T J_{i|p}^T; the
    // projection also keeps any difference between the two task-level routes out of the task).
    null_torque_ = *osm.N_T * (h.tau - task_torque);
  }
  tau = task_torque + null_torque_;

  // Diagnostics.
  e_norm_ = e.norm();
  const Eigen::VectorXd lo = ctx.model.lowerLimits(), hi = ctx.model.upperLimits(), q_star = posture(ctx.model);
  deviation_ = 0;
  V_ = 0;
  for (size_t a = 0; a < mini_.size(); ++a) {
    const int i = mini_[a];
    const double d = ctx.q(i) - q_star(static_cast<Eigen::Index>(a)), half = 0.5 * (hi(i) - lo(i));
    deviation_ = std::max(deviation_, std::abs(d) / half);
    V_ += d * d;
  }
  nd_norm_ = (*osm.N_T * dextrous).norm();
  m_combined_ = m_mini_ = 0;
  if (v_d.norm() > 1e-9) {
    const Eigen::VectorXd u = v_d.normalized();
    const double d = u.dot(osm.Lambda_inv * u);
    m_combined_ = d > 0 ? 1.0 / d : 0.0;
    // The mini alone: its block of A and its columns of J (macro joints locked).
    const Eigen::Index k = static_cast<Eigen::Index>(mini_.size());
    Eigen::MatrixXd A_mm(k, k), J_m(m, k);
    for (Eigen::Index a = 0; a < k; ++a) {
      J_m.col(a) = osm.task.J.col(mini_[static_cast<size_t>(a)]);
      for (Eigen::Index b = 0; b < k; ++b) A_mm(a, b) = osm.joint.A(mini_[static_cast<size_t>(a)], mini_[static_cast<size_t>(b)]);
    }
    const double dm = u.dot(J_m * A_mm.llt().solve(J_m.transpose()) * u);
    m_mini_ = dm > 0 ? 1.0 / dm : 0.0;
  }
}

std::vector<std::string> DextrousCoordinationController::diagnosticNames() const {
  return {"e_norm", "mini_deviation", "V", "dextrous_null_torque", "m_eff_combined", "m_eff_mini", "x_d", "y_d", "z_d"};
}

Eigen::VectorXd DextrousCoordinationController::diagnostics() const {
  Eigen::VectorXd d(9);
  d << e_norm_, deviation_, V_, nd_norm_, m_combined_, m_mini_, x_desired_;
  return d;
}

}  // namespace opspace
