#include <opspace/sim/trajectory_recorder.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <ostream>

#include <opspace/dynamics/task_jacobian.hpp>

namespace opspace {

TrajectoryRecorder::TrajectoryRecorder(const RobotModel& model, std::ostream& out, std::optional<OperationalPoint> point,
                                       bool wrench, const Controller* controller)
    : model_(model), out_(out), point_(std::move(point)), wrench_(wrench), controller_(controller) {
  if (point_ && !model_.hasLink(point_->link))
    throw BadInput("recorder: unknown link '" + point_->link + "'");
  out_ << "t";
  for (const auto& n : model_.coordinateNames()) out_ << ",q_" << n;
  for (const auto& n : model_.speedNames()) out_ << ",qdot_" << n;
  for (const auto& n : model_.speedNames()) out_ << ",tau_" << n;
  if (point_) out_ << ",x,y,z,qw,qx,qy,qz";
  if (wrench_) out_ << ",fx,fy,fz,mx,my,mz";
  if (controller_)
    for (const auto& n : controller_->diagnosticNames()) out_ << ",ctrl_" << n;
  out_ << ",kinetic_energy,potential_energy,position_constraint_error,velocity_constraint_error\n";
  out_.precision(17);
}

void TrajectoryRecorder::record(const Sample& s) {
  auto cell = [this](double v) {
    out_ << ',';
    if (std::isfinite(v)) out_ << v;
  };
  out_ << s.t;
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
  out_ << '\n';
  ++rows_;
}

}  // namespace opspace
