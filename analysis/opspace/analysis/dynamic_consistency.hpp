#pragma once
// Theorem 1 (dynamic consistency, paper section 5, eqs. 19-21), verified numerically at one
// state:
//   generalized_inverse   J Jbar = I                                   (Jbar is a right inverse)
//   eq20                  || J A^-1 (I - J^T Jbar^T) ||_2 = 0           (null-space torques never
//                                                                       reach the task)
//   uniqueness            for random generalized inverses J# = Jbar + (I - Jbar J) Y (all of
//                         them: J J# = I for every Y), the eq. 20 residual of J# against its
//                         distance || J# - Jbar ||_2: zero only at J# = Jbar
//   minimum_energy        Jbar dx is the solution of dx = J dq that minimizes 1/2 dq^T A dq,
//                         against the KKT system [A J^T; J 0] solved by full-pivot LU
//   alternatives          the eq. 20 residuals of the kinematic pseudo-inverse J+ = J^T (J J^T)^-1
//                         and of the damped least-squares inverse J^T (J J^T + rho^2 I)^-1
// Residuals are relative: eq. 20 divides by || J A^-1 ||_2, the others by the size of the
// compared quantities. Tolerances are derived from the conditioning of what is inverted:
// 64 n eps cond(Lambda^-1) for J Jbar = I and eq. 20, times cond(A) for the KKT route.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_space_model.hpp>

namespace opspace {

struct UniquenessSample {
  double distance = 0;      ///< || J# - Jbar ||_2
  double eq20_residual = 0; ///< relative
};

struct DynamicConsistencyReport {
  int n = 0, m = 0;
  double cond_A = 0, cond_Lambda_inv = 0;
  double generalized_inverse = 0, eq20 = 0, minimum_energy = 0;
  double eq20_pseudo_inverse = 0, eq20_damped = 0;  ///< the usual alternatives
  double damping = 0;                               ///< rho used for the DLS inverse
  std::vector<UniquenessSample> uniqueness;         ///< empty when n == m (J# = J^-1 is unique)
  double tolerance = 0;         ///< for generalized_inverse and eq20: 64 n eps cond(Lambda^-1)
  double energy_tolerance = 0;  ///< for minimum_energy (KKT solve): 64 n eps cond(Lambda^-1) cond(A)
  /// The smallest eq. 20 residual any J# at distance d can have is >= uniqueness_slope * d
  /// (sigma_min(Lambda^-1) / ||J A^-1||, see the .cpp); each sample is checked against it.
  double uniqueness_slope = 0;
  bool passed() const;
};

struct DynamicConsistencyOptions {
  int uniqueness_samples = 8;
  unsigned seed = 20261213u;
  double dls_damping = 1e-2;  ///< rho, relative to sigma_max(J)
};

/// `osm` must be non-singular (Lambda present); throws std::logic_error otherwise.
DynamicConsistencyReport checkDynamicConsistency(const OperationalSpaceModel& osm,
                                                 const DynamicConsistencyOptions& options = {});

}  // namespace opspace
