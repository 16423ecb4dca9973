#include "sim/controller.hpp"

#include <cmath>
#include <stdexcept>

#include "opspace/joint_space_dynamics.hpp"

namespace opspace {

void Controller::setRates(double servo_period, double parameter_period) {
  if (!(servo_period > 0) || !std::isfinite(servo_period))
    throw std::invalid_argument("servo period must be positive, got " + std::to_string(servo_period));
  if (!(parameter_period >= 0) || !std::isfinite(parameter_period))
    throw std::invalid_argument("parameter period must be >= 0, got " + std::to_string(parameter_period));
  servo_period_ = servo_period;
  parameter_period_ = parameter_period;
}

void ZeroTorqueController::servo(const ControllerContext& ctx, Eigen::VectorXd& tau) {
  tau = Eigen::VectorXd::Zero(ctx.model.nv());
}

JointPdController::JointPdController(Eigen::VectorXd q_desired, Eigen::VectorXd kp, Eigen::VectorXd kd,
                                     bool gravity_compensation)
    : q_desired_(std::move(q_desired)), kp_(std::move(kp)), kd_(std::move(kd)),
      gravity_compensation_(gravity_compensation) {
  if (kp_.size() != q_desired_.size() || kd_.size() != q_desired_.size())
    throw std::invalid_argument("joint-pd: q_desired, kp and kd must have the same length");
}

void JointPdController::servo(const ControllerContext& ctx, Eigen::VectorXd& tau) {
  if (q_desired_.size() != ctx.q.size() || ctx.q.size() != ctx.qdot.size())
    throw std::invalid_argument("joint-pd: q_desired has " + std::to_string(q_desired_.size()) +
                                " entries, the robot has " + std::to_string(ctx.q.size()) +
                                " coordinates (joint-pd needs nq = nv, no floating joint)");
  tau = kp_.cwiseProduct(q_desired_ - ctx.q) - kd_.cwiseProduct(ctx.qdot);
  if (gravity_compensation_) tau += computeGravityForces(ctx.model, ctx.state);
}

}  // namespace opspace
