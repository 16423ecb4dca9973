#include <opspace/dynamics/orientation_representation.hpp>
#include <opspace/io/detail/enum_names.hpp>
#include <opspace/errors.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

namespace opspace {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

Matrix3d skew(const Vector3d& v) {
  Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}
Matrix3d rotX(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d rotY(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d rotZ(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }

// Where a sine of the middle Euler angle (or the norm of a rotation vector) is treated as zero
// when extracting angles: below it the first and last angles are not separable.
constexpr double kLockTolerance = 1e-12;
// Below this rotation angle the closed forms cancel badly; their Taylor series are used.
constexpr double kSmallAngle = 1e-2;

// Unit quaternion (w, x, y, z) of R, w >= 0 (Shepperd's method: pivot on the largest of
// w^2, x^2, y^2, z^2 so that no division is by a small number).
Eigen::Vector4d quaternionOf(const Matrix3d& R) {
  const double t = R.trace();
  Eigen::Vector4d q;
  if (t >= R(0, 0) && t >= R(1, 1) && t >= R(2, 2)) {
    const double r = std::sqrt(1.0 + t);
    q << 0.5 * r, (R(2, 1) - R(1, 2)) / (2 * r), (R(0, 2) - R(2, 0)) / (2 * r), (R(1, 0) - R(0, 1)) / (2 * r);
  } else if (R(0, 0) >= R(1, 1) && R(0, 0) >= R(2, 2)) {
    const double r = std::sqrt(1.0 + R(0, 0) - R(1, 1) - R(2, 2));
    q << (R(2, 1) - R(1, 2)) / (2 * r), 0.5 * r, (R(0, 1) + R(1, 0)) / (2 * r), (R(0, 2) + R(2, 0)) / (2 * r);
  } else if (R(1, 1) >= R(2, 2)) {
    const double r = std::sqrt(1.0 - R(0, 0) + R(1, 1) - R(2, 2));
    q << (R(0, 2) - R(2, 0)) / (2 * r), (R(0, 1) + R(1, 0)) / (2 * r), 0.5 * r, (R(1, 2) + R(2, 1)) / (2 * r);
  } else {
    const double r = std::sqrt(1.0 - R(0, 0) - R(1, 1) + R(2, 2));
    q << (R(1, 0) - R(0, 1)) / (2 * r), (R(0, 2) + R(2, 0)) / (2 * r), (R(1, 2) + R(2, 1)) / (2 * r), 0.5 * r;
  }
  if (q(0) < 0) q = -q;
  return q.normalized();
}

Matrix3d rotationOfQuaternion(const Eigen::Vector4d& q_in) {
  const Eigen::Vector4d q = q_in.normalized();
  return Eigen::Quaterniond(q(0), q(1), q(2), q(3)).toRotationMatrix();
}

// Rotation vector of a unit quaternion with w >= 0: theta in [0, pi].
Vector3d rotationVectorOfQuaternion(const Eigen::Vector4d& q) {
  const Vector3d eps = q.tail<3>();
  const double s = eps.norm();                      // sin(theta / 2)
  const double theta = 2.0 * std::atan2(s, q(0));  // in [0, pi] for w >= 0
  // theta / sin(theta/2) -> 2 as theta -> 0 (series 2 + theta^2/12 + 7 theta^4 / 2880).
  const double k = theta < kSmallAngle ? 2.0 + theta * theta / 12.0 + 7.0 * std::pow(theta, 4) / 2880.0 : theta / s;
  return k * eps;
}

// Coefficients of the rotation vector's closed forms, with series near 0:
//   a = sin(t)/t, b = (1 - cos t)/t^2, c = (t - sin t)/t^3, and b'(t)/t, c'(t)/t.
struct RotvecCoefficients {
  double a, b, c, db_over_t, dc_over_t;
};
RotvecCoefficients rotvecCoefficients(double t) {
  RotvecCoefficients k{};
  const double t2 = t * t, t4 = t2 * t2;
  if (t < kSmallAngle) {
    k.a = 1.0 - t2 / 6.0 + t4 / 120.0;
    k.b = 0.5 - t2 / 24.0 + t4 / 720.0;
    k.c = 1.0 / 6.0 - t2 / 120.0 + t4 / 5040.0;
    k.db_over_t = -1.0 / 12.0 + t2 / 180.0 - t4 / 6720.0;
    k.dc_over_t = -1.0 / 60.0 + t2 / 1260.0 - t4 / 60480.0;
  } else {
    const double s = std::sin(t), co = std::cos(t);
    k.a = s / t;
    k.b = (1.0 - co) / t2;
    k.c = (t - s) / (t2 * t);
    k.db_over_t = (t * s - 2.0 * (1.0 - co)) / t4;
    k.dc_over_t = ((1.0 - co) * t - 3.0 * (t - s)) / (t4 * t);
  }
  return k;
}

Matrix3d rotationOfRotationVector(const Vector3d& phi) {
  const RotvecCoefficients k = rotvecCoefficients(phi.norm());
  const Matrix3d S = skew(phi);
  return Matrix3d::Identity() + k.a * S + k.b * S * S;
}

// w = B(x) x_dot for the minimal sets (B = E^-1, finite everywhere) and its time derivative.
Matrix3d eulerZyzB(const VectorXd& x) {
  const double ca = std::cos(x(0)), sa = std::sin(x(0)), cb = std::cos(x(1)), sb = std::sin(x(1));
  Matrix3d B;
  B.col(0) << 0, 0, 1;
  B.col(1) << -sa, ca, 0;
  B.col(2) << ca * sb, sa * sb, cb;
  return B;
}
Matrix3d eulerZyzBdot(const VectorXd& x, const VectorXd& xd) {
  const double ca = std::cos(x(0)), sa = std::sin(x(0)), cb = std::cos(x(1)), sb = std::sin(x(1));
  const double ad = xd(0), bd = xd(1);
  Matrix3d Bd;
  Bd.col(0).setZero();
  Bd.col(1) << -ca * ad, -sa * ad, 0;
  Bd.col(2) << -sa * sb * ad + ca * cb * bd, ca * sb * ad + sa * cb * bd, -sb * bd;
  return Bd;
}
Matrix3d eulerZyxB(const VectorXd& x) {
  const double cy = std::cos(x(0)), sy = std::sin(x(0)), cp = std::cos(x(1)), sp = std::sin(x(1));
  Matrix3d B;
  B.col(0) << 0, 0, 1;
  B.col(1) << -sy, cy, 0;
  B.col(2) << cy * cp, sy * cp, -sp;
  return B;
}
Matrix3d eulerZyxBdot(const VectorXd& x, const VectorXd& xd) {
  const double cy = std::cos(x(0)), sy = std::sin(x(0)), cp = std::cos(x(1)), sp = std::sin(x(1));
  const double yd = xd(0), pd = xd(1);
  Matrix3d Bd;
  Bd.col(0).setZero();
  Bd.col(1) << -cy * yd, -sy * yd, 0;
  Bd.col(2) << -sy * cp * yd - cy * sp * pd, cy * cp * yd - sy * sp * pd, -cp * pd;
  return Bd;
}
// Rotation vector: w = J_l(phi) phi_dot, J_l = I + b [phi]x + c [phi]x^2 (the left Jacobian of
// SO(3)); E = J_l^-1 = I - 1/2 [phi]x + ((1 - (t/2) cot(t/2)) / t^2) [phi]x^2.
Matrix3d rotvecB(const VectorXd& x) {
  const Vector3d phi = x.head<3>();
  const RotvecCoefficients k = rotvecCoefficients(phi.norm());
  const Matrix3d S = skew(phi);
  return Matrix3d::Identity() + k.b * S + k.c * S * S;
}
Matrix3d rotvecBdot(const VectorXd& x, const VectorXd& xd) {
  const Vector3d phi = x.head<3>(), phid = xd.head<3>();
  const RotvecCoefficients k = rotvecCoefficients(phi.norm());
  const double phi_dot_phid = phi.dot(phid);  // = t * t_dot
  const Matrix3d S = skew(phi), Sd = skew(phid);
  return k.db_over_t * phi_dot_phid * S + k.b * Sd + k.dc_over_t * phi_dot_phid * S * S +
         k.c * (Sd * S + S * Sd);
}

// The equivalent Euler-angle set (the second solution of the extraction).
VectorXd eulerDual(OrientationKind kind, const VectorXd& x) {
  VectorXd d(3);
  if (kind == OrientationKind::EulerZYZ)
    d << x(0) + M_PI, -x(1), x(2) + M_PI;
  else
    d << x(0) + M_PI, M_PI - x(1), x(2) + M_PI;
  return d;
}

VectorXd wrapEach(const VectorXd& v) {
  VectorXd w(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) w(i) = wrapAngle(v(i));
  return w;
}

// Among the 2 pi k shifts of rotation vector `x` (theta + 2 pi k along u), the one nearest `ref`.
Vector3d nearestRotationVector(const Vector3d& x, const Vector3d& ref) {
  const double t = x.norm();
  if (t < kLockTolerance) return x;
  const Vector3d u = x / t;
  Vector3d best = x;
  for (int k = -2; k <= 2; ++k) {
    const Vector3d c = (t + 2.0 * M_PI * k) * u;
    if ((c - ref).norm() < (best - ref).norm()) best = c;
  }
  return best;
}

}  // namespace

double wrapAngle(double a) {
  double w = std::remainder(a, 2.0 * M_PI);  // in [-pi, pi]
  if (w <= -M_PI) w += 2.0 * M_PI;
  return w;
}

namespace {
constexpr detail::EnumName<OrientationKind> kKindNames[] = {
    {OrientationKind::EulerZYZ, "euler-zyz"},  {OrientationKind::EulerZYX, "euler-zyx"},
    {OrientationKind::DirectionCosines, "dcm"}, {OrientationKind::Quaternion, "quaternion"},
    {OrientationKind::RotationVector, "rotvec"}};
}  // namespace

OrientationRepresentation OrientationRepresentation::parse(const std::string& text) {
  return OrientationRepresentation(detail::parseName(kKindNames, text, "orientation representation"));
}

std::vector<OrientationRepresentation> OrientationRepresentation::all() {
  return {OrientationRepresentation(OrientationKind::EulerZYZ), OrientationRepresentation(OrientationKind::EulerZYX),
          OrientationRepresentation(OrientationKind::DirectionCosines),
          OrientationRepresentation(OrientationKind::Quaternion),
          OrientationRepresentation(OrientationKind::RotationVector)};
}

std::string OrientationRepresentation::name() const { return detail::nameOf(kKindNames, kind_); }

int OrientationRepresentation::size() const {
  switch (kind_) {
    case OrientationKind::DirectionCosines: return 9;
    case OrientationKind::Quaternion: return 4;
    default: return 3;
  }
}

std::vector<std::string> OrientationRepresentation::coordinateNames() const {
  switch (kind_) {
    case OrientationKind::EulerZYZ: return {"alpha", "beta", "gamma"};
    case OrientationKind::EulerZYX: return {"yaw", "pitch", "roll"};
    case OrientationKind::DirectionCosines:
      return {"r11", "r21", "r31", "r12", "r22", "r32", "r13", "r23", "r33"};
    case OrientationKind::Quaternion: return {"qw", "qx", "qy", "qz"};
    case OrientationKind::RotationVector: return {"phix", "phiy", "phiz"};
  }
  return {};
}

void OrientationRepresentation::checkSize(const VectorXd& x, const char* what) const {
  if (x.size() != size())
    throw BadInput(std::string(what) + ": " + name() + " has " + std::to_string(size()) +
                                " coordinates, got " + std::to_string(x.size()));
  if (!x.allFinite()) throw BadInput(std::string(what) + ": non-finite " + name() + " coordinates");
}

VectorXd OrientationRepresentation::fromRotation(const Matrix3d& R, const VectorXd* reference) const {
  if (reference) checkSize(*reference, "reference");
  VectorXd x(size());
  switch (kind_) {
    case OrientationKind::EulerZYZ: {
      const double sb = std::hypot(R(0, 2), R(1, 2));
      x(1) = std::atan2(sb, R(2, 2));
      if (sb > kLockTolerance) {
        x(0) = std::atan2(R(1, 2), R(0, 2));
        // gamma from Rz(-alpha) R = Ry(beta) Rz(gamma), whose middle row is (s_g, c_g, 0):
        // well conditioned even close to the lock, where alpha + gamma is what matters.
        const Matrix3d M = rotZ(-x(0)) * R;
        x(2) = std::atan2(M(1, 0), M(1, 1));
      } else {  // R = Rz(alpha -/+ gamma) Ry(0 or pi): only the combination is defined
        x(0) = std::atan2(-R(0, 1), R(1, 1));
        x(2) = 0.0;
      }
      break;
    }
    case OrientationKind::EulerZYX: {
      const double cp = std::hypot(R(0, 0), R(1, 0));
      x(1) = std::atan2(-R(2, 0), cp);
      if (cp > kLockTolerance) {
        x(0) = std::atan2(R(1, 0), R(0, 0));
        // roll from Rz(-yaw) R = Ry(pitch) Rx(roll), whose middle row is (0, c_r, -s_r).
        const Matrix3d M = rotZ(-x(0)) * R;
        x(2) = std::atan2(-M(1, 2), M(1, 1));
      } else {
        x(0) = std::atan2(-R(0, 1), R(1, 1));
        x(2) = 0.0;
      }
      break;
    }
    case OrientationKind::DirectionCosines:
      x = Eigen::Map<const VectorXd>(R.data(), 9);  // column-major: r1, r2, r3
      break;
    case OrientationKind::Quaternion: x = quaternionOf(R); break;
    case OrientationKind::RotationVector: x = rotationVectorOfQuaternion(quaternionOf(R)); break;
  }
  if (!reference) return x;
  const VectorXd& ref = *reference;
  switch (kind_) {
    case OrientationKind::EulerZYZ:
    case OrientationKind::EulerZYX: {
      const VectorXd a = ref + wrapEach(x - ref);
      const VectorXd b = ref + wrapEach(eulerDual(kind_, x) - ref);
      return (a - ref).norm() <= (b - ref).norm() ? a : b;
    }
    case OrientationKind::Quaternion: return x.dot(ref) < 0 ? VectorXd(-x) : x;
    case OrientationKind::RotationVector: return nearestRotationVector(x.head<3>(), ref.head<3>());
    case OrientationKind::DirectionCosines: return x;
  }
  return x;
}

Matrix3d OrientationRepresentation::toRotation(const VectorXd& x) const {
  checkSize(x, "toRotation");
  switch (kind_) {
    case OrientationKind::EulerZYZ: return rotZ(x(0)) * rotY(x(1)) * rotZ(x(2));
    case OrientationKind::EulerZYX: return rotZ(x(0)) * rotY(x(1)) * rotX(x(2));
    case OrientationKind::DirectionCosines: return Eigen::Map<const Matrix3d>(normalized(x).data());
    case OrientationKind::Quaternion: return rotationOfQuaternion(x.head<4>());
    case OrientationKind::RotationVector: return rotationOfRotationVector(x.head<3>());
  }
  return Matrix3d::Identity();
}

MatrixXd OrientationRepresentation::Eplus(const VectorXd& x) const {
  checkSize(x, "E^+");
  switch (kind_) {
    case OrientationKind::EulerZYZ: return eulerZyzB(x);
    case OrientationKind::EulerZYX: return eulerZyxB(x);
    case OrientationKind::RotationVector: return rotvecB(x);
    case OrientationKind::DirectionCosines:
    case OrientationKind::Quaternion: {
      // E^T E = c I on the manifold (c = 2 for direction cosines, 1/4 for unit quaternions).
      const MatrixXd Ex = E(x, 0.0);
      return (Ex.transpose() * Ex).ldlt().solve(Ex.transpose());
    }
  }
  return {};
}

MatrixXd OrientationRepresentation::E(const VectorXd& x, double singular_margin) const {
  checkSize(x, "E");
  switch (kind_) {
    case OrientationKind::DirectionCosines: {
      MatrixXd Ex(9, 3);
      for (int i = 0; i < 3; ++i) Ex.middleRows<3>(3 * i) = -skew(x.segment<3>(3 * i));  // r_i_dot = w x r_i
      return Ex;
    }
    case OrientationKind::Quaternion: {
      MatrixXd Ex(4, 3);  // q_dot = 1/2 [0; w] * q  (w in the reference frame)
      const Vector3d eps = x.tail<3>();
      Ex.row(0) = -0.5 * eps.transpose();
      Ex.bottomRows<3>() = 0.5 * (x(0) * Matrix3d::Identity() - skew(eps));
      return Ex;
    }
    default: {
      const double m = margin(x);
      if (m <= singular_margin)
        throw RepresentationSingularity(name() + " coordinates are singular here (margin " + std::to_string(m) +
                                        " <= " + std::to_string(singular_margin) + ")");
      return Matrix3d(Eplus(x)).inverse();
    }
  }
}

MatrixXd OrientationRepresentation::Edot(const VectorXd& x, const VectorXd& xdot, double singular_margin) const {
  checkSize(x, "E_dot");
  checkSize(xdot, "E_dot (x_dot)");
  switch (kind_) {
    case OrientationKind::DirectionCosines: {
      MatrixXd Ed(9, 3);
      for (int i = 0; i < 3; ++i) Ed.middleRows<3>(3 * i) = -skew(xdot.segment<3>(3 * i));
      return Ed;
    }
    case OrientationKind::Quaternion: {
      MatrixXd Ed(4, 3);
      const Vector3d eps_d = xdot.tail<3>();
      Ed.row(0) = -0.5 * eps_d.transpose();
      Ed.bottomRows<3>() = 0.5 * (xdot(0) * Matrix3d::Identity() - skew(eps_d));
      return Ed;
    }
    default: {
      // E = B^-1  =>  E_dot = -E B_dot E.
      const MatrixXd Ex = E(x, singular_margin);
      Matrix3d Bd;
      if (kind_ == OrientationKind::EulerZYZ)
        Bd = eulerZyzBdot(x, xdot);
      else if (kind_ == OrientationKind::EulerZYX)
        Bd = eulerZyxBdot(x, xdot);
      else
        Bd = rotvecBdot(x, xdot);
      return -Ex * Bd * Ex;
    }
  }
}

double OrientationRepresentation::margin(const VectorXd& x) const {
  checkSize(x, "margin");
  const MatrixXd B = minimal() ? Eplus(x) : E(x, 0.0);
  const Eigen::JacobiSVD<MatrixXd> svd(B);
  const VectorXd s = svd.singularValues();
  return s(0) > 0 ? s(s.size() - 1) / s(0) : 0.0;
}

VectorXd OrientationRepresentation::coordinateError(const VectorXd& x_desired, const VectorXd& x) const {
  checkSize(x_desired, "coordinateError (desired)");
  checkSize(x, "coordinateError");
  switch (kind_) {
    case OrientationKind::EulerZYZ:
    case OrientationKind::EulerZYX: {
      const VectorXd a = wrapEach(x_desired - x), b = wrapEach(eulerDual(kind_, x_desired) - x);
      return a.norm() <= b.norm() ? a : b;
    }
    case OrientationKind::Quaternion: return (x_desired.dot(x) < 0 ? VectorXd(-x_desired) : x_desired) - x;
    case OrientationKind::RotationVector: return nearestRotationVector(x_desired.head<3>(), x.head<3>()) - x;
    case OrientationKind::DirectionCosines: return x_desired - x;
  }
  return x_desired - x;
}

VectorXd OrientationRepresentation::normalized(const VectorXd& x) const {
  checkSize(x, "normalized");
  switch (kind_) {
    case OrientationKind::Quaternion: {
      if (x.norm() == 0) throw BadInput("normalized: zero quaternion");
      return x.normalized();
    }
    case OrientationKind::DirectionCosines: {  // nearest rotation (polar decomposition)
      const Eigen::JacobiSVD<Matrix3d> svd(Eigen::Map<const Matrix3d>(x.data()), Eigen::ComputeFullU | Eigen::ComputeFullV);
      Matrix3d D = Matrix3d::Identity();
      D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
      const Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
      return Eigen::Map<const VectorXd>(R.data(), 9);
    }
    default: return x;
  }
}

Vector3d rotationVectorError(const Matrix3d& R_desired, const Matrix3d& R) {
  return rotationVectorOfQuaternion(quaternionOf(R_desired * R.transpose()));
}

Vector3d quaternionError(const Matrix3d& R_desired, const Matrix3d& R) {
  return 2.0 * quaternionOf(R_desired * R.transpose()).tail<3>();
}

}  // namespace opspace
