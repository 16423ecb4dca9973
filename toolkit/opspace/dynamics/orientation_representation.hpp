#pragma once
// Orientation coordinates x_r of a frame and their relation to the angular velocity (paper
// §3.2): x_r_dot = E_r(x_r) w   (the rotation block of eq. 4, J = E J_o).
//
// R is the orientation of a frame L in a reference frame T (R = R_TL) and w is L's angular
// velocity expressed in T, so that R_dot = [w]x R. Every representation provides
//   x(R)        coordinates of R (with an optional reference for continuity),
//   R(x)        the rotation back,
//   E(x)        m_r x 3, x_r_dot = E w,
//   E^+(x)      3 x m_r, w = E^+ x_r_dot: the inverse for the minimal sets, and for the
//               non-minimal sets the left inverse on the tangent space of the constraint
//               manifold (E^+ E = I_3; E E^+ projects onto the tangent space),
//   E_dot(x, x_dot),
//   margin(x)   sigma_min / sigma_max of E^+ in [0, 1]: 0 at a representation singularity.
// The formulas, with their derivations, are in docs/orientation.md.

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

namespace opspace {

enum class OrientationKind {
  EulerZYZ,          ///< (alpha, beta, gamma): R = Rz(alpha) Ry(beta) Rz(gamma)
  EulerZYX,          ///< (yaw, pitch, roll): R = Rz(yaw) Ry(pitch) Rx(roll)
  DirectionCosines,  ///< the 9 entries of R, column by column (r1; r2; r3)
  Quaternion,        ///< Euler parameters (w, x, y, z), unit norm
  RotationVector,    ///< phi = theta u, R = exp([phi]x)
};

/// Thrown when a quantity is requested at a representation singularity (e.g. E of Euler angles
/// at gimbal lock). It is about the coordinates, never about the robot's dynamics.
class RepresentationSingularity : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class OrientationRepresentation {
 public:
  explicit OrientationRepresentation(OrientationKind kind) : kind_(kind) {}
  /// "euler-zyz", "euler-zyx", "dcm", "quaternion" or "rotvec"; throws std::invalid_argument.
  static OrientationRepresentation parse(const std::string& text);
  static std::vector<OrientationRepresentation> all();

  OrientationKind kind() const { return kind_; }
  std::string name() const;  ///< the token parse() accepts
  int size() const;          ///< m_r: 3, 3, 9, 4, 3
  bool minimal() const { return size() == 3; }
  std::vector<std::string> coordinateNames() const;

  /// Coordinates of R. Without `reference`: Euler angles in (-pi, pi] with beta in [0, pi]
  /// (ZYZ) or pitch in [-pi/2, pi/2] (ZYX), at gimbal lock the last angle is 0; quaternion with
  /// w >= 0; rotation vector with theta in [0, pi]. With `reference`: the equivalent set
  /// nearest to it (Euler angles: 2 pi shifts and the second solution; quaternion: the sign;
  /// rotation vector: theta + 2 pi k), so that a sampled trajectory stays continuous.
  Eigen::VectorXd fromRotation(const Eigen::Matrix3d& R, const Eigen::VectorXd* reference = nullptr) const;
  Eigen::Matrix3d toRotation(const Eigen::VectorXd& x) const;

  /// m_r x 3. Throws RepresentationSingularity where margin(x) <= singular_margin.
  Eigen::MatrixXd E(const Eigen::VectorXd& x, double singular_margin = kDefaultSingularMargin) const;
  /// 3 x m_r, always finite (for Euler angles and the rotation vector it is the matrix mapping
  /// x_r_dot to w; for direction cosines and quaternions E^+ = E^T / c, E^T E = c I).
  Eigen::MatrixXd Eplus(const Eigen::VectorXd& x) const;
  /// m_r x 3. Throws RepresentationSingularity where margin(x) <= singular_margin.
  Eigen::MatrixXd Edot(const Eigen::VectorXd& x, const Eigen::VectorXd& xdot,
                       double singular_margin = kDefaultSingularMargin) const;
  double margin(const Eigen::VectorXd& x) const;

  /// x_d - x in these coordinates with wrap-around handled: Euler angles use the equivalent
  /// set of x_d nearest x and wrap each difference into (-pi, pi]; quaternions take the sign of
  /// x_d nearest x; rotation vectors take the theta + 2 pi k of x_d nearest x.
  Eigen::VectorXd coordinateError(const Eigen::VectorXd& x_desired, const Eigen::VectorXd& x) const;

  /// Projects x onto the constraint manifold (unit quaternion, orthonormal R); identity for
  /// the minimal sets. Throws std::invalid_argument for a wrong size or non-finite entries.
  Eigen::VectorXd normalized(const Eigen::VectorXd& x) const;

  static constexpr double kDefaultSingularMargin = 1e-6;

 private:
  void checkSize(const Eigen::VectorXd& x, const char* what) const;
  OrientationKind kind_;
};

/// Rotation-vector error log(R_d R^T), expressed in T: the rotation that takes R to R_d,
/// |e| <= pi. Continuous except where the angle reaches pi.
Eigen::Vector3d rotationVectorError(const Eigen::Matrix3d& R_desired, const Eigen::Matrix3d& R);
/// Quaternion error 2 vec(q_d * conj(q)) with the sign that makes the scalar part >= 0:
/// 2 sin(theta/2) u, equal to the rotation-vector error to first order.
Eigen::Vector3d quaternionError(const Eigen::Matrix3d& R_desired, const Eigen::Matrix3d& R);

/// Wraps an angle into (-pi, pi].
double wrapAngle(double a);

}  // namespace opspace
