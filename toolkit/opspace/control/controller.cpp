#include <opspace/control/controller.hpp>

#include <Simbody.h>
#include <opspace/errors.hpp>

#include <cmath>
#include <stdexcept>

#include <opspace/dynamics/joint_space_dynamics.hpp>

namespace opspace {

void Controller::setRates(double servo_period, double parameter_period) {
  if (!(servo_period > 0) || !std::isfinite(servo_period))
    throw BadInput("servo period must be positive, got " + std::to_string(servo_period));
  if (!(parameter_period >= 0) || !std::isfinite(parameter_period))
    throw BadInput("parameter period must be >= 0, got " + std::to_string(parameter_period));
  servo_period_ = servo_period;
  parameter_period_ = parameter_period;
}

void ZeroTorqueController::servo(const ControllerContext& ctx, Eigen::VectorXd& tau) {
  tau = Eigen::VectorXd::Zero(ctx.model.nv());
}

std::vector<std::pair<int, int>> JointPdController::actuatedJoints(const RobotModel& model) {
  std::vector<std::pair<int, int>> out;
  for (const auto& j : model.joints())
    if (j.nq == 1 && j.nu == 1 && j.q_index >= 0 && !j.mimic_of) out.emplace_back(j.q_index, j.u_index);
  return out;
}

JointPdController::JointPdController(const RobotModel& model, Eigen::VectorXd q_desired, Eigen::VectorXd kp,
                                     Eigen::VectorXd kd, bool gravity_compensation)
    : joints_(actuatedJoints(model)), q_desired_(std::move(q_desired)), kp_(std::move(kp)), kd_(std::move(kd)),
      gravity_compensation_(gravity_compensation) {
  const auto n = static_cast<Eigen::Index>(joints_.size());
  if (q_desired_.size() != n || kp_.size() != n || kd_.size() != n)
    throw BadInput("joint-pd: q_desired, kp and kd need " + std::to_string(n) +
                                " entries (one per actuated joint), got " + std::to_string(q_desired_.size()) + ", " +
                                std::to_string(kp_.size()) + ", " + std::to_string(kd_.size()));
}

struct JointPdController::StateCache {
  const RobotModel* model = nullptr;
  SimTK::State state;
};

JointPdController::~JointPdController() = default;

void JointPdController::servo(const ControllerContext& ctx, Eigen::VectorXd& tau) {
  tau = Eigen::VectorXd::Zero(ctx.model.nv());
  Eigen::VectorXd g = Eigen::VectorXd::Zero(ctx.model.nv());
  if (gravity_compensation_) {
    if (!state_ || state_->model != &ctx.model) state_ = std::make_unique<StateCache>(StateCache{&ctx.model, ctx.model.defaultState()});
    ctx.model.setState(state_->state, ctx.q, Eigen::VectorXd::Zero(ctx.model.nv()));
    g = computeGravityForces(ctx.model, state_->state);
  }
  for (size_t k = 0; k < joints_.size(); ++k) {
    const auto [qi, ui] = joints_[k];
    const auto i = static_cast<Eigen::Index>(k);
    tau(ui) = kp_(i) * (q_desired_(i) - ctx.q(qi)) - kd_(i) * ctx.qdot(ui) + g(ui);
  }
}

}  // namespace opspace
