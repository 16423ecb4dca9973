#pragma once
// The translational inertia ellipsoid of an operational point (paper §4): the principal
// effective masses m_k = 1 / mu_k and their directions, with mu_k, u_k the eigenpairs of the
// force-row block (Lambda^-1)_vv of Lambda^-1 = J A^-1 J^T. m_k is the mass felt by a pure force
// along u_k (the point's rotation left free where the task has rotation rows); equivalently
// the smallest kinetic energy of a motion whose translational velocity is u_k is m_k / 2.

#include <Eigen/Core>
#include <vector>

#include <opspace/dynamics/operational_point.hpp>
#include <opspace/dynamics/operational_space_model.hpp>

namespace opspace {

struct InertiaEllipsoid {
  std::vector<int> rows;       ///< the task rows that are force rows (vx, vy, vz), task indices
  std::vector<int> axes;       ///< the base axis (0, 1, 2) of each of those rows
  Eigen::VectorXd mass;        ///< per principal axis, largest first (+inf where mu_k <= 1e-12 max mu)
  Eigen::MatrixXd directions;  ///< 3 x d, column k the unit direction of axis k in the base frame (sign: largest entry > 0)
  Eigen::MatrixXd task_directions;  ///< d x d, the same in the force rows' coordinates
  double anisotropy = 0;       ///< m_max / m_min (+inf at a singularity)
};

/// Throws BadInput when the task has no force rows.
InertiaEllipsoid translationalInertiaEllipsoid(const OperationalSpaceModel& osm, const TaskSelection& task);

/// The task rows that are force rows (v rows 0..2), as task indices, and their base axes.
std::vector<int> forceRows(const TaskSelection& task, std::vector<int>* axes = nullptr);

}  // namespace opspace
