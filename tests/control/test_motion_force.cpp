// toolkit/control/motion_force: the generalized selection matrices, the composition of eqs.
// 11-14 against a hand-computed case, the decoupling of eqs. 15-16 at the acceleration level
// against Simbody's forward dynamics, and the null-space projectors: the dynamically
// consistent one leaves the task acceleration untouched (round-off); J+ and DLS do not.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <iostream>

#include <opspace/control/motion_force.hpp>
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
  bad(0) = NAN;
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
    SimTK::State s = stateAt(model, rnd.q(model), rnd.qdot(model));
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
    SimTK::State s = stateAt(model, rnd.q(model), rnd.qdot(model));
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
    auto disturbance = [&](NullSpaceInverse kind) {
      const Eigen::MatrixXd NT = nullSpaceProjector(osm.task.J, osm.joint.A, kind, 1e-2);
      return (taskAcceleration(osm.task.J.transpose() * F + NT * gamma0) - base).norm();
    };
    // Scale: what Gamma_0 would do to the task unprojected; round-off grows with cond(Lambda^-1).
    const double unprojected = (osm.task.J * osm.joint.A.llt().solve(gamma0)).norm();
    const double consistent = disturbance(NullSpaceInverse::DynamicallyConsistent);
    EXPECT_LE(consistent, roundoff(7, osm.cond_Lambda_inv) * unprojected) << "unprojected " << unprojected;
    worst_consistent = std::max(worst_consistent, consistent);
    best_pinv = std::min(best_pinv, disturbance(NullSpaceInverse::PseudoInverse));
    best_dls = std::min(best_dls, disturbance(NullSpaceInverse::DampedLeastSquares));
    // The projector of the toolkit's model is the same as the one built here.
    EXPECT_TRUE(matricesNear(nullSpaceProjector(osm.task.J, osm.joint.A, NullSpaceInverse::DynamicallyConsistent),
                             *osm.N_T, 1e-9));
  }
  std::cout << "[ task-acceleration disturbance by a 10 N m posture torque: Jbar " << worst_consistent
            << " (worst), J+ " << best_pinv << " (smallest), DLS " << best_dls << " (smallest) m/s^2 or rad/s^2 ]\n";
  EXPECT_GT(best_pinv, 1e5 * worst_consistent);
  EXPECT_GT(best_dls, 1e5 * worst_consistent);
  EXPECT_THROW(nullSpaceProjector(Eigen::MatrixXd::Identity(6, 7), Eigen::MatrixXd::Identity(7, 7),
                                  NullSpaceInverse::DampedLeastSquares, 0.0),
               std::invalid_argument);
  EXPECT_THROW(parseNullSpaceInverse("transpose"), std::invalid_argument);
}

}  // namespace
}  // namespace opspace::test
