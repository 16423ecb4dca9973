#pragma once
// Numerical checks of an operational-space model against identities and against Simbody's own
// forward dynamics (no integration). Each returns the size of a residual that should be
// round-off; callers compare it with a tolerance scaled to the problem.

#include <Eigen/Core>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_space_model.hpp>

namespace opspace {

struct IdentityResiduals {
  double J_Jbar_minus_I = 0;    ///< max |J Jbar - I|                       (Jbar is a right inverse)
  double NT_squared_minus_NT = 0;  ///< max |N^T N^T - N^T|                  (a projector)
  double J_Ainv_N = 0;          ///< max |J A^-1 N^T|  (eq. 20: null-space torques do not move x)
  double Lambda_asymmetry = 0;  ///< max |Lambda - Lambda^T|
  double Lambda_min_eigenvalue = 0;
};

/// Needs a non-singular model (Lambda present); throws std::logic_error otherwise.
IdentityResiduals checkIdentities(const OperationalSpaceModel& osm);

/// eq. (22): applies Gamma = J^T F to a copy of `state`, asks Simbody for qddot (its own O(n)
/// forward dynamics, constraints included), forms xddot = J qddot + Jdot qdot and returns
/// max |Lambda xddot + mu + p - F| / max(1, max |F|).
double checkTaskDynamics(const RobotModel& model, const SimTK::State& state,
                         const OperationalSpaceModel& osm, const Eigen::VectorXd& F);

}  // namespace opspace
