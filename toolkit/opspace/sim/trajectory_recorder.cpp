#include <opspace/sim/trajectory_recorder.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <ostream>

#include <opspace/dynamics/task_jacobian.hpp>

namespace opspace {

namespace {

std::vector<std::string> columnsOf(const RobotModel& model, const std::optional<OperationalPoint>& point, bool wrench,
                                   const Controller* controller) {
  if (point && !model.hasLink(point->link)) throw BadInput("recorder: unknown link '" + point->link + "'");
  std::vector<std::string> c{"t"};
  for (const auto& n : model.coordinateNames()) c.push_back("q_" + n);
  for (const auto& n : model.speedNames()) c.push_back("qdot_" + n);
  for (const auto& n : model.speedNames()) c.push_back("tau_" + n);
  if (point)
    for (const char* n : {"x", "y", "z", "qw", "qx", "qy", "qz"}) c.emplace_back(n);
  if (wrench)
    for (const char* n : {"fx", "fy", "fz", "mx", "my", "mz"}) c.emplace_back(n);
  if (controller)
    for (const auto& n : controller->diagnosticNames()) c.push_back("ctrl_" + n);
  for (const char* n : {"kinetic_energy", "potential_energy", "position_constraint_error", "velocity_constraint_error"})
    c.emplace_back(n);
  return c;
}

}  // namespace

TrajectoryRecorder::TrajectoryRecorder(const RobotModel& model, std::ostream& out, std::optional<OperationalPoint> point,
                                       bool wrench, const Controller* controller)
    : model_(model), point_(std::move(point)), wrench_(wrench), controller_(controller),
      csv_(out, columnsOf(model, point_, wrench, controller)) {}

void TrajectoryRecorder::record(const Sample& s) {
  auto cell = [this](double v) { csv_.cell(v); };
  cell(s.t);
  const Eigen::VectorXd q = model_.q(s.state), qd = model_.qdot(s.state);
  for (Eigen::Index i = 0; i < q.size(); ++i) cell(q(i));
  for (Eigen::Index i = 0; i < qd.size(); ++i) cell(qd(i));
  for (Eigen::Index i = 0; i < s.tau.size(); ++i) cell(s.tau(i));
  if (point_) {
    TaskKinematics tk;
    computeTaskKinematics(model_, s.state, *point_, tk);
    Eigen::Quaterniond quat(tk.R_BL);
    if (quat.w() < 0) quat.coeffs() *= -1;
    for (int i = 0; i < 3; ++i) cell(tk.p_BP(i));
    cell(quat.w());
    cell(quat.x());
    cell(quat.y());
    cell(quat.z());
  }
  if (wrench_) {
    for (int i = 0; i < 6; ++i) cell(s.wrench.size() == 6 ? s.wrench(i) : std::numeric_limits<double>::quiet_NaN());
  }
  if (controller_) {
    const Eigen::VectorXd d = controller_->diagnostics();
    const size_t names = controller_->diagnosticNames().size();
    for (size_t i = 0; i < names; ++i)
      cell(static_cast<Eigen::Index>(i) < d.size() ? d(static_cast<Eigen::Index>(i)) : std::numeric_limits<double>::quiet_NaN());
  }
  const auto& system = model_.system();
  cell(system.calcKineticEnergy(s.state));
  cell(system.calcPotentialEnergy(s.state));
  cell(positionConstraintError(s.state));
  cell(velocityConstraintError(s.state));
  csv_.endRow();
}

}  // namespace opspace
