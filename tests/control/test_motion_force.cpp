// toolkit/control/motion_force: the generalized selection matrices, the composition of eqs.
// 11-14 against a hand-computed case, the decoupling of eqs. 15-16 at the acceleration level
// against Simbody's forward dynamics, and the null-space projectors: the dynamically
// consistent one leaves the task acceleration untouched (round-off); J+ and DLS do not.

#include <limits>
#include <Simbody.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <iostream>

#include <opspace/control/motion_force.hpp>
#include <opspace/errors.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

opspace::ShippedRobot shipped(const std::string& name) { return findShippedRobot(name); }

TEST(GeneralizedSelection, ProjectorsInARotatedFrame) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  const auto sel = GeneralizedSelection::parse("fz,mx", R);
  EXPECT_EQ(sel.forceDimension(), 2);
  const Mat6 O = sel.omega(), Ob = sel.omegaBar();
  EXPECT_TRUE(matricesNear(O * O, O, 0, 1e-15));
  EXPECT_TRUE(matricesNear(O * Ob, Mat6::Zero(), 0, 1e-15));
  EXPECT_TRUE(matricesNear(O + Ob, Mat6::Identity(), 0, 0));
  // The force block is n n^T along the frame's z axis; the moment block along its x axis.
  const Eigen::Vector3d z = R.col(2), x = R.col(0);
  EXPECT_TRUE(matricesNear(Ob.topLeftCorner<3, 3>(), z * z.transpose(), 0, 1e-15));
  EXPECT_TRUE(matricesNear(Ob.bottomRightCorner<3, 3>(), x * x.transpose(), 0, 1e-15));
  EXPECT_EQ(GeneralizedSelection::parse("all-motion").forceDimension(), 0);
  EXPECT_EQ(GeneralizedSelection::parse("fx,fy,fz,mx,my,mz").forceDimension(), 6);
  EXPECT_THROW(GeneralizedSelection::parse("fz,fw"), std::invalid_argument);
  EXPECT_THROW(GeneralizedSelection::parse("fz,fz"), std::invalid_argument);
  EXPECT_THROW(GeneralizedSelection({true, true, true, true, true, true}, 2.0 * Eigen::Matrix3d::Identity()),
               std::invalid_argument);
}

TEST(ComposeMotionForce, HandComputedCase) {
  // Diagonal Lambda so that each component can be written out by hand; force control along z.
  TaskDynamicsEstimate est;
  est.Lambda = Vec6(2, 3, 4, 5, 6, 7).asDiagonal();
  est.mu << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  est.p << 0, 0, 9.81, 0, 0, 0;
  const auto sel = GeneralizedSelection::parse("fz");
  Vec6 Fm, Ff, Fd;
  Fm << 1, -1, 100, 2, -2, 3;   // the z entry must be ignored (a force direction)
  Ff << 50, 50, 0.5, 50, 50, 50;  // only the z entry counts
  Fd << 7, 7, 10, 7, 7, 7;        // only the z entry counts
  const Vec6 F = composeMotionForce(est, sel, Fm, Ff, Fd);
  Vec6 expected;
  expected << 2 * 1 + 0.1, 3 * -1 + 0.2, 4 * 0.5 + 0.3 + 9.81 + 10, 5 * 2 + 0.4, 6 * -2 + 0.5, 7 * 3 + 0.6;
  EXPECT_TRUE(matricesNear(F, expected, 0, 1e-14));
  Vec6 bad = Fm;
  bad(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(composeMotionForce(est, sel, bad, Ff, Fd), std::invalid_argument);
}

// eqs. 15-16 with perfect estimates, no contact (F_s = 0) and F_desired = 0: the task
// acceleration is Omega F*_motion + Omega_bar F*_af exactly, whatever Lambda is.
TEST(ComposeMotionForce, DecouplesTheTaskAccelerationsInSimbody) {
  const auto robot = shipped("puma560");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn(robot.tip, Eigen::Vector3d(0, 0, 0.1));
  RandomConfigurations rnd;
  const auto sel = GeneralizedSelection::parse("fz,my", Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix());
  int checked = 0;
  for (int k = 0; k < 10; ++k) {
    // q̇ before q: a call's arguments are evaluated in no fixed order, and these are the draws gcc made.
    const Eigen::VectorXd drawn_qd = rnd.qdot(model);
    const Eigen::VectorXd drawn_q = rnd.q(model);
    SimTK::State s = stateAt(model, drawn_q, drawn_qd);
    const OperationalSpaceModel osm = osmAt(model, s, point);
    if (osm.singular || osm.cond_Lambda_inv > 1e6) continue;
    TaskDynamicsEstimate est{*osm.Lambda, *osm.mu, *osm.p};
    Vec6 Fm, Ff;
    for (int i = 0; i < 6; ++i) {
      Fm(i) = rnd.uniform(-2, 2);
      Ff(i) = rnd.uniform(-2, 2);
    }
    const Vec6 F = composeMotionForce(est, sel, Fm, Ff, Vec6::Zero());
    model.setJointForces(s, osm.task.J.transpose() * F);  // eq. (14)
    model.system().realize(s, SimTK::Stage::Acceleration);
    const Vec6 theta_dot = osm.task.J * model.qddot(s) + osm.task.Jdot_qdot;
    EXPECT_TRUE(matricesNear(theta_dot, sel.omega() * Fm + sel.omegaBar() * Ff, 0,
                             roundoff(6, osm.cond_Lambda_inv) * std::max(1.0, F.cwiseAbs().maxCoeff())));
    ++checked;
  }
  EXPECT_GE(checked, 6);
}

// Theorem 1 in closed form: Gamma = J^T F + N^T Gamma_0. With the dynamically consistent N^T
// the task acceleration does not depend on Gamma_0; with J+ and DLS it does.
TEST(NullSpace, OnlyTheDynamicallyConsistentProjectorLeavesTheTaskAlone) {
  const auto robot = shipped("panda");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn(robot.tip, Eigen::Vector3d(0, 0, 0.1));
  RandomConfigurations rnd;
  double worst_consistent = 0, best_pinv = 1e300, best_dls = 1e300;
  for (int k = 0; k < 10; ++k) {
    // q̇ before q: a call's arguments are evaluated in no fixed order, and these are the draws gcc made.
    const Eigen::VectorXd drawn_qd = rnd.qdot(model);
    const Eigen::VectorXd drawn_q = rnd.q(model);
    SimTK::State s = stateAt(model, drawn_q, drawn_qd);
    const OperationalSpaceModel osm = osmAt(model, s, point);
    if (osm.singular) continue;
    const Vec6 F = *osm.mu + *osm.p;
    Eigen::VectorXd gamma0(7);
    for (int i = 0; i < 7; ++i) gamma0(i) = rnd.uniform(-10, 10);  // a posture torque, N m
    auto taskAcceleration = [&](const Eigen::VectorXd& tau) {
      SimTK::State st = s;
      model.setJointForces(st, tau);
      model.system().realize(st, SimTK::Stage::Acceleration);
      return Vec6(osm.task.J * model.qddot(st) + osm.task.Jdot_qdot);
    };
    const Vec6 base = taskAcceleration(osm.task.J.transpose() * F);
    auto disturbance = [&](const NullSpaceInverse& kind) {
      const Eigen::MatrixXd NT = nullSpaceProjector(osm.task.J, osm.joint.A, kind);
      return (taskAcceleration(osm.task.J.transpose() * F + NT * gamma0) - base).norm();
    };
    // Scale: what Gamma_0 would do to the task unprojected; round-off grows with cond(Lambda^-1).
    const double unprojected = (osm.task.J * osm.joint.A.llt().solve(gamma0)).norm();
    const double consistent = disturbance(NullSpaceInverse::dynamicallyConsistent());
    EXPECT_LE(consistent, roundoff(7, osm.cond_Lambda_inv) * unprojected) << "unprojected " << unprojected;
    worst_consistent = std::max(worst_consistent, consistent);
    best_pinv = std::min(best_pinv, disturbance(NullSpaceInverse::pseudoInverse()));
    best_dls = std::min(best_dls, disturbance(NullSpaceInverse::dampedLeastSquares()));
    // The projector of the toolkit's model is the same as the one built here.
    EXPECT_TRUE(matricesNear(nullSpaceProjector(osm.task.J, osm.joint.A, NullSpaceInverse::dynamicallyConsistent()),
                             *osm.N_T, 1e-9));
  }
  std::cout << "[ task-acceleration disturbance by a 10 N m posture torque: Jbar " << worst_consistent
            << " (worst), J+ " << best_pinv << " (smallest), DLS " << best_dls << " (smallest) m/s^2 or rad/s^2 ]\n";
  EXPECT_GT(best_pinv, 1e5 * worst_consistent);
  EXPECT_GT(best_dls, 1e5 * worst_consistent);
  NullSpaceInverse undamped = NullSpaceInverse::dampedLeastSquares();
  undamped.inverse.parameter = 0.0;
  EXPECT_THROW(nullSpaceProjector(Eigen::MatrixXd::Identity(6, 7), Eigen::MatrixXd::Identity(7, 7), undamped), BadInput);
  EXPECT_THROW(NullSpaceInverse::parse("transpose"), BadInput);
  // An inverse without its parameter takes RegularizedInverse's default (damp: 1e-3), which is
  // not the null space's DLS default (1e-2); the canonical text always carries the number.
  EXPECT_EQ(NullSpaceInverse::parse("kinematic:damp").describe(), "damped-least-squares:0.001");
  EXPECT_EQ(NullSpaceInverse::parse("damped-least-squares").describe(), "damped-least-squares:0.01");
}

// The null-space inverses are one vocabulary with the operational-space model's
// (RegularizedInverse): each text form means what it says, each projector equals its closed
// form by another route, and the dynamic metric with a damped inverse is exactly the N^T of the
// model computed with that inverse.
TEST(NullSpace, InversesAreTheRegularizedInversesOfTheModel) {
  for (const char* text : {"dynamically-consistent", "pseudo-inverse", "damped-least-squares:0.01", "kinematic:truncate",
                           "dynamically-consistent:damp:0.001", "kinematic:truncate:1e-06"})
    EXPECT_EQ(NullSpaceInverse::parse(text).describe(), text);
  EXPECT_EQ(NullSpaceInverse::parse("damped-least-squares"), NullSpaceInverse::dampedLeastSquares(1e-2));
  EXPECT_EQ(NullSpaceInverse::parse("kinematic"), NullSpaceInverse::pseudoInverse());
  EXPECT_EQ(NullSpaceInverse::parse("dynamically-consistent:exact"), NullSpaceInverse::dynamicallyConsistent());
  // The recorded text parses back to the same inverse, every digit kept.
  const NullSpaceInverse odd = NullSpaceInverse::dampedLeastSquares(0.0123456789012345);
  EXPECT_EQ(NullSpaceInverse::parse(odd.describe()), odd) << odd.describe();
  for (const char* bad : {"pseudo-inverse:damp", "dynamically-consistent:damp:0", "damped-least-squares:x", "kinematic:fast",
                          "damped-least-squares:", "dynamically-consistent:"})
    EXPECT_THROW(NullSpaceInverse::parse(bad), BadInput) << bad;

  const auto robot = shipped("panda");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn(robot.tip, Eigen::Vector3d(0, 0, 0.1));
  RandomConfigurations rnd;
  const Eigen::MatrixXd I7 = Eigen::MatrixXd::Identity(7, 7);
  for (int k = 0; k < 5; ++k) {
    // q̇ before q: a call's arguments are evaluated in no fixed order, and these are the draws gcc made.
    const Eigen::VectorXd drawn_qd = rnd.qdot(model);
    const Eigen::VectorXd drawn_q = rnd.q(model);
    SimTK::State s = stateAt(model, drawn_q, drawn_qd);
    const OperationalSpaceModel osm = osmAt(model, s, point);
    ASSERT_FALSE(osm.singular);
    const Eigen::MatrixXd& J = osm.task.J;
    const Eigen::MatrixXd& A = osm.joint.A;
    const Eigen::MatrixXd JJt = J * J.transpose();
    // J+ by the normal equations (LU), not by the eigendecomposition.
    const Eigen::MatrixXd pinv = J.transpose() * JJt.inverse();
    EXPECT_TRUE(matricesNear(nullSpaceProjector(J, A, NullSpaceInverse::pseudoInverse()), I7 - J.transpose() * pinv.transpose(), 1e-8));
    // damp: l / (l^2 + rho^2) on M = J J^T is M (M^2 + rho^2 I)^-1, rho = 1e-2 l_max.
    const double rho = 1e-2 * JJt.selfadjointView<Eigen::Lower>().eigenvalues().maxCoeff();
    const Eigen::MatrixXd damped = J.transpose() * (JJt * JJt + rho * rho * Eigen::MatrixXd::Identity(6, 6)).inverse() * JJt;
    EXPECT_TRUE(matricesNear(nullSpaceProjector(J, A, NullSpaceInverse::dampedLeastSquares()), I7 - J.transpose() * damped.transpose(), 1e-8));
    // The dynamic metric with damp: Jbar_damp = A^-1 J^T L (L^2 + rho^2 I)^-1 with L = Lambda^-1
    // as the operational-space model computes it, rho = 1e-3 l_max.
    const Eigen::MatrixXd& L = osm.Lambda_inv;
    const double rho_L = 1e-3 * L.selfadjointView<Eigen::Lower>().eigenvalues().maxCoeff();
    const Eigen::MatrixXd Jbar_damp =
        A.llt().solve(J.transpose()) * L * (L * L + rho_L * rho_L * Eigen::MatrixXd::Identity(6, 6)).inverse();
    const Eigen::MatrixXd NT_damp = nullSpaceProjector(J, A, NullSpaceInverse::parse("dynamically-consistent:damp:0.001"));
    EXPECT_TRUE(matricesNear(NT_damp, I7 - J.transpose() * Jbar_damp.transpose(), 1e-7));
    EXPECT_FALSE(matricesNear(NT_damp, *osm.N_T, 1e-6)) << "the damping must show";
  }
  {
    // At a singular configuration (the Panda stretched out, q = 0) the model itself regularises
    // Lambda^-1 with its inverse; the projector with the same inverse is the model's N^T.
    SimTK::State s = stateAt(model, Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7));
    OperationalSpaceOptions opt;
    opt.inverse = RegularizedInverse::damp(1e-3);
    const OperationalSpaceModel singular = osmAt(model, s, point, opt);
    ASSERT_TRUE(singular.singular);
    ASSERT_TRUE(singular.N_T.has_value());
    EXPECT_TRUE(matricesNear(nullSpaceProjector(singular.task.J, singular.joint.A,
                                                NullSpaceInverse::parse("dynamically-consistent:damp:0.001")),
                             *singular.N_T, 1e-8));
  }
  // A rank-deficient J: the exact inverses do not exist, the regularised ones do (and are finite).
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2, 3);
  J(0, 0) = 1.0;
  J(1, 0) = 1.0;  // two equal rows
  EXPECT_THROW(nullSpaceProjector(J, Eigen::MatrixXd::Identity(3, 3), NullSpaceInverse::pseudoInverse()), Singular);
  EXPECT_THROW(nullSpaceProjector(J, Eigen::MatrixXd::Identity(3, 3), NullSpaceInverse::dynamicallyConsistent()), Singular);
  EXPECT_TRUE(nullSpaceProjector(J, Eigen::MatrixXd::Identity(3, 3), NullSpaceInverse::dampedLeastSquares()).allFinite());
  const Eigen::MatrixXd NT = nullSpaceProjector(J, Eigen::MatrixXd::Identity(3, 3), NullSpaceInverse::parse("kinematic:truncate"));
  EXPECT_TRUE(matricesNear(J * NT.transpose(), Eigen::MatrixXd::Zero(2, 3), 1e-12)) << "truncate: J N = 0 on the regular part";
}

}  // namespace
}  // namespace opspace::test
