// Orientation representations on their own (no robot): round trips R -> x -> R, E against
// finite differences of x(R(t)), E_dot against finite differences of E(x(t)), the tangent-space
// inverse, every representation singularity, continuity through the branch cuts, and the
// orientation error functions.

#include <limits>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <opspace/dynamics/orientation_representation.hpp>
#include "support/matrix_compare.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

Matrix3d expSO3(const Vector3d& phi) {
  const double t = phi.norm();
  return t == 0 ? Matrix3d::Identity() : Eigen::AngleAxisd(t, phi / t).toRotationMatrix();
}
Matrix3d rot(double angle, const Vector3d& axis) { return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(); }

class RandomRotations {
 public:
  RandomRotations() : rng_(testSeed()) {}
  Matrix3d next() {
    std::normal_distribution<double> n(0, 1);
    return Eigen::Quaterniond(n(rng_), n(rng_), n(rng_), n(rng_)).normalized().toRotationMatrix();
  }
  Vector3d vector(double scale) {
    std::uniform_real_distribution<double> u(-scale, scale);
    return {u(rng_), u(rng_), u(rng_)};
  }

 private:
  std::mt19937 rng_;
};

/// The rotations that hurt: identity, gimbal locks of both Euler sets, rotations by pi and
/// just short of / past pi, and tiny rotations (series branches).
std::vector<Matrix3d> hardRotations() {
  return {Matrix3d::Identity(),
          rot(M_PI, Vector3d::UnitX()),
          rot(M_PI, Vector3d(1, 2, 3)),
          rot(M_PI - 1e-9, Vector3d(-1, 0.5, 2)),
          rot(M_PI / 2, Vector3d::UnitY()),
          rot(-M_PI / 2, Vector3d::UnitY()) * rot(0.3, Vector3d::UnitX()),
          rot(0.7, Vector3d::UnitZ()),
          rot(M_PI, Vector3d::UnitY()) * rot(0.4, Vector3d::UnitZ()),
          rot(1e-9, Vector3d(0.3, -0.2, 0.9)),
          rot(3e-3, Vector3d(1, 1, 0)),
          rot(2e-2, Vector3d(0, 1, 1))};
}

class Representation : public ::testing::TestWithParam<OrientationRepresentation> {};

TEST_P(Representation, RoundTripRotationToCoordinatesAndBack) {
  const auto rep = GetParam();
  RandomRotations rr;
  std::vector<Matrix3d> rs = hardRotations();
  for (int i = 0; i < 200; ++i) rs.push_back(rr.next());
  for (const Matrix3d& R : rs) {
    const VectorXd x = rep.fromRotation(R);
    ASSERT_EQ(x.size(), rep.size());
    ASSERT_TRUE(x.allFinite());
    EXPECT_TRUE(matricesNear(rep.toRotation(x), R, 0, 1e-14)) << rep.name() << " x = " << x.transpose();
    // And from coordinates: x -> R -> x is the identity on the canonical branch.
    EXPECT_TRUE(matricesNear(rep.toRotation(rep.fromRotation(rep.toRotation(x))), R, 0, 1e-14));
  }
}

TEST_P(Representation, ConstraintOfNonMinimalSetsHolds) {
  const auto rep = GetParam();
  RandomRotations rr;
  for (int i = 0; i < 50; ++i) {
    const VectorXd x = rep.fromRotation(rr.next());
    EXPECT_TRUE(matricesNear(rep.normalized(x), x, 0, 4 * kEps));
    const MatrixXd E = rep.E(x), Ep = rep.Eplus(x);
    EXPECT_TRUE(matricesNear(Ep * E, Matrix3d::Identity(), 0, 1e-13)) << "E^+ is a left inverse";
    const MatrixXd P = E * Ep;  // projector onto the tangent space
    EXPECT_TRUE(matricesNear(P * P, P, 0, 1e-13));
    EXPECT_TRUE(matricesNear(P, P.transpose(), 0, 1e-13)) << "orthogonal projector (Moore-Penrose)";
    if (!rep.minimal()) {
      const double c = rep.kind() == OrientationKind::Quaternion ? 0.25 : 2.0;
      EXPECT_TRUE(matricesNear(E.transpose() * E, c * Matrix3d::Identity(), 0, 1e-14));
      EXPECT_DOUBLE_EQ(rep.margin(x), 1.0);
    }
  }
}

// x_dot = E w: central differences of x(exp([w] t) R) with the continuous branch.
TEST_P(Representation, EMatchesFiniteDifferencesOfCoordinates) {
  const auto rep = GetParam();
  RandomRotations rr;
  std::vector<Matrix3d> rs;
  for (int i = 0; i < 100; ++i) rs.push_back(rr.next());
  for (const Matrix3d& R : hardRotations()) rs.push_back(R);
  const double h = 1e-6;
  int checked = 0;
  for (const Matrix3d& R : rs) {
    const VectorXd x = rep.fromRotation(R);
    if (rep.margin(x) < 1e-3) continue;  // the singular ones are tested below
    const Vector3d w = rr.vector(1.0);
    const VectorXd xp = rep.fromRotation(expSO3(w * h) * R, &x), xm = rep.fromRotation(expSO3(-w * h) * R, &x);
    const VectorXd fd = (xp - xm) / (2 * h);
    // Central-difference truncation O(h^2 |x'''|) plus round-off eps |x| / h, scaled by 1/margin.
    EXPECT_TRUE(matricesNear(rep.E(x) * w, fd, 0, 1e-8 / rep.margin(x))) << rep.name() << " x = " << x.transpose();
    ++checked;
  }
  EXPECT_GE(checked, 100);
}

// E_dot(x, x_dot) against central differences of E(x(t)) along x(t) = x(R(t)), R(t) = exp([w] t) R.
TEST_P(Representation, EdotMatchesFiniteDifferencesOfE) {
  const auto rep = GetParam();
  RandomRotations rr;
  const double h = 1e-6;
  for (int i = 0; i < 100; ++i) {
    const Matrix3d R = i < 3 ? rot(1e-3 * (i + 1), Vector3d(1, -1, 2)) : rr.next();  // includes the series branch
    const VectorXd x = rep.fromRotation(R);
    if (rep.margin(x) < 1e-2) continue;
    const Vector3d w = rr.vector(1.0);
    const VectorXd xdot = rep.E(x) * w;
    const VectorXd xp = rep.fromRotation(expSO3(w * h) * R, &x), xm = rep.fromRotation(expSO3(-w * h) * R, &x);
    const MatrixXd fd = (rep.E(xp) - rep.E(xm)) / (2 * h);
    EXPECT_TRUE(matricesNear(rep.Edot(x, xdot), fd, 0, 1e-7 / std::pow(rep.margin(x), 3))) << rep.name();
  }
}

TEST_P(Representation, ContinuousBranchFollowsATrajectoryThroughEveryCut) {
  // Rotate through 4 pi in small steps (crossing the angle-pi cut, the quaternion sign flip,
  // the Euler wrap at +-pi and, for the y axis, the ZYX gimbal lock): with the reference, each
  // step moves x by no more than |E| times the step angle (first order, with 50% slack).
  const auto rep = GetParam();
  const int steps = 4000;
  const double step = 4 * M_PI / steps;
  for (const Vector3d& axis : {Vector3d(0, 0, 1), Vector3d(1, 2, 3).normalized(), Vector3d(0, 1, 0)}) {
    VectorXd prev = rep.fromRotation(rot(0.3, Vector3d::UnitX()));
    int checked = 0;
    for (int k = 1; k <= steps; ++k) {
      const Matrix3d R = rot(step * k, axis) * rot(0.3, Vector3d::UnitX());
      const VectorXd x = rep.fromRotation(R, &prev);
      ASSERT_TRUE(matricesNear(rep.toRotation(x), R, 0, 1e-12)) << rep.name() << " step " << k;
      if (rep.margin(prev) > 1e-3 && rep.margin(x) > 1e-3) {
        const double bound = 1.5 * std::max(rep.E(prev).norm(), rep.E(x).norm()) * step;
        EXPECT_LE((x - prev).norm(), bound) << rep.name() << " axis " << axis.transpose() << " step " << k;
        ++checked;
      }
      prev = x;
    }
    EXPECT_GT(checked, steps * 9 / 10);
  }
}

TEST_P(Representation, CoordinateErrorIsSmallForNearbyOrientations) {
  const auto rep = GetParam();
  RandomRotations rr;
  std::vector<Matrix3d> rs = hardRotations();
  for (int i = 0; i < 100; ++i) rs.push_back(rr.next());
  for (const Matrix3d& R : rs) {
    const Vector3d dphi = rr.vector(1e-4);
    const VectorXd x = rep.fromRotation(R), xd = rep.fromRotation(expSO3(dphi) * R);
    const VectorXd e = rep.coordinateError(xd, x);
    // The error is the coordinate change of a small rotation: |e| ~ |E| |dphi| (Euler angles
    // near a lock can still move by O(1) in the first and last angle; skip those).
    if (rep.margin(x) > 1e-2) {
      EXPECT_LT(e.norm(), 10 * dphi.norm() / rep.margin(x)) << rep.name() << " " << e.transpose();
    }
    EXPECT_TRUE(matricesNear(rep.coordinateError(x, x), VectorXd::Zero(rep.size()), 0, 1e-15));
  }
}

INSTANTIATE_TEST_SUITE_P(All, Representation, ::testing::ValuesIn(OrientationRepresentation::all()),
                         [](const auto& p) {
                           std::string n = p.param.name();
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(EulerAngles, GimbalLockIsReportedNotDividedBy) {
  const auto zyz = OrientationRepresentation::parse("euler-zyz");
  const auto zyx = OrientationRepresentation::parse("euler-zyx");
  for (const Matrix3d& R : {Matrix3d(Matrix3d::Identity()), rot(0.4, Vector3d::UnitZ()),
                            Matrix3d(rot(M_PI, Vector3d::UnitY()) * rot(0.2, Vector3d::UnitZ()))}) {
    const VectorXd x = zyz.fromRotation(R);
    EXPECT_LT(zyz.margin(x), 1e-12);
    EXPECT_THROW(zyz.E(x), RepresentationSingularity);
    EXPECT_TRUE(zyz.Eplus(x).allFinite());
    EXPECT_TRUE(matricesNear(zyz.toRotation(x), R, 0, 1e-15));
  }
  for (double pitch : {M_PI / 2, -M_PI / 2}) {
    const Matrix3d R = rot(0.3, Vector3d::UnitZ()) * rot(pitch, Vector3d::UnitY()) * rot(-0.8, Vector3d::UnitX());
    const VectorXd x = zyx.fromRotation(R);
    EXPECT_NEAR(x(1), pitch, 1e-8);
    EXPECT_LT(zyx.margin(x), 1e-7);
    EXPECT_THROW(zyx.E(x), RepresentationSingularity);
    EXPECT_TRUE(matricesNear(zyx.toRotation(x), R, 0, 1e-14));
  }
  // Near the lock the margin goes to zero like |sin(beta)| and E grows like 1/|sin(beta)|.
  for (double beta : {1e-1, 1e-3, 1e-5}) {
    VectorXd x(3);
    x << 0.3, beta, -0.5;
    EXPECT_NEAR(zyz.margin(x) / std::sin(beta), 1.0 / std::sqrt(2.0), 0.5) << beta;
    EXPECT_NEAR(zyz.E(x).cwiseAbs().maxCoeff() * std::sin(beta), 1.0, 0.1) << beta;
  }
}

TEST(EulerAngles, WrapAroundInTheError) {
  const auto zyx = OrientationRepresentation::parse("euler-zyx");
  VectorXd a(3), b(3);
  a << M_PI - 0.01, 0.2, -M_PI + 0.02;
  b << -M_PI + 0.01, 0.2, M_PI - 0.02;
  const VectorXd e = zyx.coordinateError(b, a);
  EXPECT_NEAR(e(0), 0.02, 1e-14);
  EXPECT_NEAR(e(1), 0.0, 1e-14);
  EXPECT_NEAR(e(2), -0.04, 1e-14);
  EXPECT_DOUBLE_EQ(wrapAngle(M_PI), M_PI);
  EXPECT_DOUBLE_EQ(wrapAngle(-M_PI), M_PI);
  EXPECT_NEAR(wrapAngle(3 * M_PI + 0.1), -M_PI + 0.1, 1e-14);
}

TEST(Quaternion, SignFlipIsTheSameOrientation) {
  const auto qr = OrientationRepresentation::parse("quaternion");
  const Matrix3d R = rot(M_PI - 1e-3, Vector3d(0.2, 1, -0.4));
  const VectorXd q = qr.fromRotation(R);
  EXPECT_GE(q(0), 0.0);
  const VectorXd neg = -q;
  EXPECT_TRUE(matricesNear(qr.toRotation(neg), R, 0, 1e-15));
  EXPECT_TRUE(matricesNear(qr.fromRotation(R, &neg), neg, 0, 0));
  EXPECT_TRUE(matricesNear(qr.coordinateError(neg, q), VectorXd::Zero(4), 0, 0));
  // At exactly pi (w = 0) both signs are canonical; E stays full rank.
  const VectorXd q_pi = qr.fromRotation(rot(M_PI, Vector3d(1, 2, 3)));
  EXPECT_NEAR(q_pi(0), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(qr.margin(q_pi), 1.0);
}

TEST(RotationVector, BranchAtPiAndSingularityAtTwoPi) {
  const auto rv = OrientationRepresentation::parse("rotvec");
  const Vector3d u = Vector3d(1, -2, 0.5).normalized();
  // Just past pi the canonical coordinates jump to the opposite side; the continuous branch
  // keeps theta > pi along u.
  const VectorXd before = rv.fromRotation(rot(M_PI - 1e-6, u));
  const VectorXd after = rv.fromRotation(rot(M_PI + 1e-6, u));
  EXPECT_GT((after - before).norm(), 6.0);
  const VectorXd after_cont = rv.fromRotation(rot(M_PI + 1e-6, u), &before);
  EXPECT_LT((after_cont - before).norm(), 1e-5);
  EXPECT_NEAR(after_cont.norm(), M_PI + 1e-6, 1e-12);
  // E is regular at pi (only x(R) has a cut there) and singular at 2 pi.
  EXPECT_GT(rv.margin(before), 0.3);
  VectorXd near_2pi = (2 * M_PI - 1e-7) * u;
  EXPECT_LT(rv.margin(near_2pi), 1e-6);
  EXPECT_THROW(rv.E(near_2pi), RepresentationSingularity);
}

TEST(OrientationErrors, RotationVectorAndQuaternionErrors) {
  RandomRotations rr;
  for (int i = 0; i < 100; ++i) {
    const Matrix3d R = rr.next();
    Vector3d e = rr.vector(1.5);
    if (e.norm() > 3.0) e *= 3.0 / e.norm();
    const Matrix3d Rd = expSO3(e) * R;  // e rotates R onto Rd, expressed in the reference frame
    EXPECT_TRUE(matricesNear(rotationVectorError(Rd, R), e, 0, 1e-13));
    const Vector3d qe = quaternionError(Rd, R);
    EXPECT_TRUE(matricesNear(qe, 2 * std::sin(e.norm() / 2) * e.normalized(), 0, 1e-14));
  }
  EXPECT_TRUE(matricesNear(rotationVectorError(Matrix3d::Identity(), Matrix3d::Identity()), Vector3d::Zero(), 0, 0));
}

TEST(OrientationRepresentation, BadInputIsNamed) {
  EXPECT_THROW(OrientationRepresentation::parse("euler-xyz"), std::invalid_argument);
  try {
    OrientationRepresentation::parse("euler-xyz");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'euler-xyz'"), std::string::npos);
  }
  const auto qr = OrientationRepresentation::parse("quaternion");
  EXPECT_THROW(qr.E(VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(qr.normalized(VectorXd::Zero(4)), std::invalid_argument);
  VectorXd bad(4);
  bad << 1, 0, std::numeric_limits<double>::quiet_NaN(), 0;
  EXPECT_THROW(qr.toRotation(bad), std::invalid_argument);
}

}  // namespace
}  // namespace opspace::test
