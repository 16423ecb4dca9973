#pragma once
// The one conversion boundary between Simbody's types and Eigen (platform note P3: no
// file-scope `using namespace SimTK`). Everything above toolkit/model speaks Eigen.

#include <Simbody.h>

#include <Eigen/Core>

namespace opspace {

inline Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }
inline SimTK::Vec3 toSimTK(const Eigen::Vector3d& v) { return {v(0), v(1), v(2)}; }

inline Eigen::Matrix3d toEigen(const SimTK::Mat33& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
  return r;
}
inline SimTK::Mat33 toSimTK(const Eigen::Matrix3d& m) {
  SimTK::Mat33 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
  return r;
}

/// Copies a SimTK::Vector into an Eigen vector of the same size (resizes the output).
inline void copyTo(const SimTK::Vector& v, Eigen::VectorXd& out) {
  out.resize(v.size());
  for (int i = 0; i < v.size(); ++i) out(i) = v[i];
}
inline void copyTo(const Eigen::VectorXd& v, SimTK::Vector& out) {
  out.resize(static_cast<int>(v.size()));
  for (int i = 0; i < out.size(); ++i) out[i] = v(i);
}
inline void copyTo(const SimTK::Matrix& m, Eigen::MatrixXd& out) {
  out.resize(m.nrow(), m.ncol());
  for (int i = 0; i < m.nrow(); ++i)
    for (int j = 0; j < m.ncol(); ++j) out(i, j) = m(i, j);
}

}  // namespace opspace
