#pragma once
// Inertial properties near a kinematic singularity (paper section 5.3; issue #6). With
// J = U S V^T and u the task direction of the smallest singular value sigma_min:
//   m_singular   = 1 / (u^T Lambda^-1 u)   the effective mass along the singular direction;
//                  it grows like 1 / sigma_min^2 as the arm approaches the singularity;
//   Lambda_perp  = (U_perp^T Lambda^-1 U_perp)^-1   the task inertia restricted to the
//                  orthogonal complement; it stays finite at the singularity.
// Both come from Lambda^-1 = J A^-1 J^T, which is always defined, so they are computed at the
// singularity too (no Lambda needed).

#include <Eigen/Core>

#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/dynamics/singularity_measures.hpp>

namespace opspace {

struct SingularInertia {
  double sigma_min = 0;
  Eigen::VectorXd singular_direction;          ///< u (task space), unit
  double m_singular = 0;                       ///< +inf exactly at the singularity
  Eigen::VectorXd lambda_perp_eigenvalues;     ///< ascending, size m - 1
  int rank = 0;
};

SingularInertia singularInertia(const OperationalSpaceModel& osm, double relative_tolerance = 1e-8);

}  // namespace opspace
