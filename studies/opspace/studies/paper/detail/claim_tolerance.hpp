#pragma once
// Internal: the round-off allowances the claims share.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <limits>

#include <opspace/dynamics/operational_space_model.hpp>

namespace opspace::studies::paper::detail {

inline double maxAbs(const Eigen::MatrixXd& m) { return m.size() ? m.cwiseAbs().maxCoeff() : 0.0; }

/// cond(A) of a symmetric positive-definite matrix, from its eigenvalues.
inline double symmetricCondition(const Eigen::MatrixXd& A) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A, Eigen::EigenvaluesOnly).eigenvalues();
  return ev(ev.size() - 1) / ev(0);
}

/// 64 n eps cond(A) cond(Lambda^-1): what a route that solves with A and inverts Lambda^-1 may
/// lose to round-off, relative (n = the model's speeds).
inline double dynamicsTolerance(const OperationalSpaceModel& osm) {
  const Eigen::Index n = osm.joint.A.rows();
  return 64.0 * static_cast<double>(n) * std::numeric_limits<double>::epsilon() * symmetricCondition(osm.joint.A) *
         osm.cond_Lambda_inv;
}

}  // namespace opspace::studies::paper::detail
