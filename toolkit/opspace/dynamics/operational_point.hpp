#pragma once
// The operational point (paper §3.1): a point fixed on a link, a task frame in which its
// velocity is expressed, and the selection of task rows.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace opspace {

/// Rows of the basic task vector [v; w] (eq. 5) kept by a task. Indices 0-2 are the linear
/// velocity (x, y, z), 3-5 the angular velocity (x, y, z), all in the task frame.
struct TaskSelection {
  std::vector<int> rows{0, 1, 2, 3, 4, 5};

  static TaskSelection full() { return {{0, 1, 2, 3, 4, 5}}; }
  static TaskSelection position() { return {{0, 1, 2}}; }
  static TaskSelection orientation() { return {{3, 4, 5}}; }
  /// Planar task (x, y, theta_z) for mechanisms moving in the task frame's x-y plane.
  static TaskSelection planar() { return {{0, 1, 5}}; }
  /// Throws std::invalid_argument on an empty, repeated or out-of-range selection.
  static TaskSelection fromRows(const std::vector<int>& rows);
  /// "full", "position", "orientation", "planar", or a list of row names/indices such as
  /// "vx,vy,wz" or "0,1,5". Throws std::invalid_argument with the offending token.
  static TaskSelection parse(const std::string& text);

  int size() const { return static_cast<int>(rows.size()); }
  std::string describe() const;  ///< "vx,vy,wz"
};

struct OperationalPoint {
  std::string link;                            ///< URDF link carrying the point
  Eigen::Vector3d p_L = Eigen::Vector3d::Zero();  ///< the point in the link frame (m)
  /// Orientation of the task frame T in the base frame; J_o rows are expressed in T.
  /// Identity: the task is expressed in the base frame, as in eq. (5).
  Eigen::Matrix3d R_BT = Eigen::Matrix3d::Identity();
  TaskSelection task = TaskSelection::full();
};

}  // namespace opspace
