#pragma once
// A tidy CSV of a simulation, one row per output sample:
//   t, q_<coordinate>..., qdot_<speed>..., tau_<speed>...,
//   [x, y, z, qw, qx, qy, qz]            the operational point and its link's orientation (base frame)
//   [fx, fy, fz, mx, my, mz]             the force/torque sensor reading
//   [ctrl_<name>...]                     the controller's diagnostics at its last tick
//   kinetic_energy, potential_energy,    Simbody's, contact springs included
//   position_constraint_error, velocity_constraint_error   (max |.|; 0 without constraints)
// Written by the one CsvWriter (<opspace/io/csv_writer.hpp>): shortest round-trip numbers,
// "inf" for infinities, an empty cell for a value that does not exist (NaN).

#include <iosfwd>
#include <optional>

#include <opspace/io/csv_writer.hpp>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_point.hpp>
#include <opspace/sim/simulation.hpp>

namespace opspace {

class TrajectoryRecorder {
 public:
  /// `controller` (optional) adds its diagnostics as ctrl_<name> columns.
  TrajectoryRecorder(const RobotModel& model, std::ostream& out, std::optional<OperationalPoint> point, bool wrench,
                     const Controller* controller = nullptr);
  void record(const Sample& sample);
  long rows() const { return csv_.rows(); }

 private:
  const RobotModel& model_;
  std::optional<OperationalPoint> point_;
  bool wrench_;
  const Controller* controller_;
  CsvWriter csv_;
};

}  // namespace opspace
