#pragma once
// Shortcuts: a realized state and the operational-space model at (q, qdot).

#include <Simbody.h>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_space_model.hpp>

namespace opspace::test {

inline SimTK::State stateAt(const RobotModel& model, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& qdot) {
  SimTK::State s = model.defaultState();
  model.setState(s, q, qdot);
  return s;
}
inline SimTK::State stateAt(const RobotModel& model, const Eigen::VectorXd& q) {
  return stateAt(model, q, Eigen::VectorXd::Zero(model.nv()));
}

inline OperationalSpaceModel osmAt(const RobotModel& model, const SimTK::State& s,
                                   const OperationalPoint& point,
                                   const OperationalSpaceOptions& options = {}) {
  OperationalSpaceModel out;
  computeOperationalSpaceModel(model, s, point, options, out);
  return out;
}

inline OperationalPoint pointOn(const std::string& link, const Eigen::Vector3d& p = Eigen::Vector3d::Zero(),
                                const TaskSelection& task = TaskSelection::full()) {
  OperationalPoint op;
  op.link = link;
  op.p_L = p;
  op.task = task;
  return op;
}

}  // namespace opspace::test
