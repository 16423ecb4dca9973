#pragma once
// Internal: the operational point's acceleration as Simbody computes it (its body's station
// and angular accelerations), the route the claims compare the model's eq. 22 and its null
// space against: neither J nor Jdot qdot of the route under test enters it.

#include <Eigen/Core>
#include <Simbody.h>

#include <opspace/dynamics/operational_point.hpp>
#include <opspace/model/robot_model.hpp>

namespace opspace::studies::paper::detail {

/// At a state realized to Stage::Acceleration: rows [a; alpha] in the task frame, the task's rows.
inline Eigen::VectorXd pointAcceleration(const RobotModel& model, const SimTK::State& state, const OperationalPoint& point) {
  const LinkFrame frame = model.linkFrame(point.link);
  const SimTK::MobilizedBody& body = model.matter().getMobilizedBody(SimTK::MobilizedBodyIndex(frame.body));
  const Eigen::Vector3d station = frame.p_BL + frame.R_BL * point.p_L;
  const SimTK::Vec3 a = body.findStationAccelerationInGround(state, SimTK::Vec3(station(0), station(1), station(2)));
  const SimTK::Vec3 alpha = body.getBodyAngularAcceleration(state);
  Eigen::Matrix<double, 6, 1> a6;
  a6 << a[0], a[1], a[2], alpha[0], alpha[1], alpha[2];
  a6.head<3>() = point.R_BT.transpose() * a6.head<3>();
  a6.tail<3>() = point.R_BT.transpose() * a6.tail<3>();
  Eigen::VectorXd out(static_cast<Eigen::Index>(point.task.rows.size()));
  for (Eigen::Index i = 0; i < out.size(); ++i) out(i) = a6(point.task.rows[static_cast<size_t>(i)]);
  return out;
}

}  // namespace opspace::studies::paper::detail
