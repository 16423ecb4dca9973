// Task quantities in x-coordinates on the shipped robots: the representation-invariance check
// (analysis/representation_invariance) over seeded sweeps, mu(x) against a finite-difference
// route for Jdot qdot, eq. (3) in x-coordinates against Simbody's forward dynamics, and
// representation singularities reported as such.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <opspace/analysis/consistency_checks.hpp>
#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/task_coordinates.hpp>
#include <opspace/analysis/representation_invariance.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

struct Arm {
  const char* name;
  const char* task;
};
void PrintTo(const Arm& a, std::ostream* os) { *os << a.name << "/" << a.task; }

opspace::ShippedRobot shipped(const std::string& name) { return findShippedRobot(name); }

class ArmInCoordinates : public ::testing::TestWithParam<Arm> {
 protected:
  void SetUp() override {
    robot_ = shipped(GetParam().name);
    model_ = std::make_unique<RobotModel>(RobotModel::fromUrdfFile(robot_.urdf_path));
    point_ = pointOn(robot_.tip, Eigen::Vector3d(0.02, -0.01, 0.05), TaskSelection::parse(GetParam().task));
  }
  TaskCoordinates coordinatesAt(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                const OrientationRepresentation& rep, const Eigen::VectorXd* ref = nullptr,
                                OperationalSpaceModel* basic_out = nullptr) const {
    const SimTK::State s = stateAt(*model_, q, qd);
    const OperationalSpaceModel basic = osmAt(*model_, s, point_);
    TaskCoordinates tc;
    computeTaskCoordinates(basic, point_, qd, rep, tc, ref);
    if (basic_out) *basic_out = basic;
    return tc;
  }
  opspace::ShippedRobot robot_;
  std::unique_ptr<RobotModel> model_;
  OperationalPoint point_;
};

TEST_P(ArmInCoordinates, InvariancePassesOverASeededSweep) {
  InvarianceSweepOptions options;
  options.random_samples = 30;
  options.seed = testSeed();
  const InvarianceSweep sweep = sweepRepresentationInvariance(*model_, point_, options);
  EXPECT_TRUE(sweep.passed());
  ASSERT_EQ(sweep.rows.size(), 5u);
  for (const auto& row : sweep.rows) {
    EXPECT_EQ(row.failed, 0) << row.representation;
    EXPECT_EQ(row.evaluated, sweep.samples);
    // Most configurations are regular; the singular task frames make the Euler sets singular.
    EXPECT_GE(row.evaluated - row.representation_singular - row.dynamics_singular, 25) << row.representation;
    if (row.representation == "euler-zyz" || row.representation == "euler-zyx") {
      EXPECT_GE(row.representation_singular, 1) << row.representation;
    }
    for (const auto& [check, ratio] : row.worst_ratio) EXPECT_LE(ratio, 1.0) << row.representation << " " << check;
  }
}

// mu(x) with the E_dot term, against a route that never uses E_dot: Jdot_x qdot from central
// differences of J_x(q) = E(x(q)) J_o(q) along q(t) = q + t qdot.
TEST_P(ArmInCoordinates, MuMatchesFiniteDifferenceRoute) {
  RandomConfigurations rnd;
  const double h = 1e-6;
  for (const auto& rep : OrientationRepresentation::all()) {
    int checked = 0;
    for (int k = 0; k < 8; ++k) {
      const Eigen::VectorXd q = rnd.q(*model_), qd = rnd.qdot(*model_, 1.0);
      OperationalSpaceModel basic;
      const TaskCoordinates tc = coordinatesAt(q, qd, rep, nullptr, &basic);
      if (tc.representation_singular || !tc.Lambda || tc.margin < 1e-2 || basic.cond_Lambda_inv > 1e7) continue;
      const TaskCoordinates tp = coordinatesAt(q + h * qd, qd, rep, &tc.x);
      const TaskCoordinates tm = coordinatesAt(q - h * qd, qd, rep, &tc.x);
      ASSERT_TRUE(tp.J && tm.J);
      const Eigen::VectorXd jdot_qdot_fd = (*tp.J - *tm.J) / (2 * h) * qd;
      EXPECT_TRUE(matricesNear(*tc.Jdot_qdot, jdot_qdot_fd, 1e-7, 1e-9)) << rep.name();
      const Eigen::MatrixXd Jbar_x = basic.joint.A.partialPivLu().solve(tc.J->transpose()) * *tc.Lambda;
      const Eigen::VectorXd mu_fd = Jbar_x.transpose() * basic.joint.b - *tc.Lambda * jdot_qdot_fd;
      EXPECT_TRUE(matricesNear(*tc.mu, mu_fd, 1e-6 * basic.cond_Lambda_inv / 1e3 + 1e-7, 1e-9)) << rep.name();
      ++checked;
    }
    EXPECT_GE(checked, 4) << rep.name();
  }
}

// eq. (3) in x-coordinates against Simbody's forward dynamics, with no E_dot on the measuring
// side: Gamma = J_x^T F, qddot from Simbody, and xddot from central differences of
// x_dot = E(x(q)) J_o(q) qdot along the resulting motion q(t) = q + t qdot + t^2/2 qddot.
// Then Lambda xddot + mu + p = P F, P = E E^+ (= I for the minimal sets).
TEST_P(ArmInCoordinates, EquationThreeHoldsAgainstSimbodyForwardDynamics) {
  RandomConfigurations rnd;
  const double h = 1e-5;
  for (const auto& rep : OrientationRepresentation::all()) {
    int checked = 0;
    for (int k = 0; k < 8; ++k) {
      const Eigen::VectorXd q = rnd.q(*model_), qd = rnd.qdot(*model_, 1.0);
      SimTK::State s = stateAt(*model_, q, qd);
      const OperationalSpaceModel basic = osmAt(*model_, s, point_);
      TaskCoordinates tc;
      computeTaskCoordinates(basic, point_, qd, rep, tc);
      if (tc.representation_singular || !tc.Lambda || tc.margin < 1e-2 || basic.cond_Lambda_inv > 1e7) continue;
      // A force that asks for a moderate acceleration (|xddot| ~ 1), so that the motion's third
      // derivative, and with it the difference's truncation error, stays small.
      Eigen::VectorXd a(tc.x.size());
      for (Eigen::Index i = 0; i < a.size(); ++i) a(i) = rnd.uniform(-1, 1);
      const Eigen::VectorXd F = *tc.Lambda * a + *tc.mu + *tc.p;
      model_->setJointForces(s, tc.J->transpose() * F);
      model_->system().realize(s, SimTK::Stage::Acceleration);
      const Eigen::VectorXd qdd = model_->qddot(s);
      const Eigen::VectorXd xdot_p = coordinatesAt(q + h * qd + 0.5 * h * h * qdd, qd + h * qdd, rep, &tc.x).xdot;
      const Eigen::VectorXd xdot_m = coordinatesAt(q - h * qd + 0.5 * h * h * qdd, qd - h * qdd, rep, &tc.x).xdot;
      const Eigen::VectorXd xddot = (xdot_p - xdot_m) / (2 * h);
      const Eigen::VectorXd lhs = *tc.Lambda * xddot + *tc.mu + *tc.p;
      const Eigen::VectorXd PF = *tc.E * tc.E_plus * F;
      const double scale = std::max({F.cwiseAbs().maxCoeff(), tc.p->cwiseAbs().maxCoeff(),
                                     (*tc.Lambda * xddot).cwiseAbs().maxCoeff()});
      // O(h^2) truncation and eps/h round-off of the differences, amplified by |Lambda|.
      EXPECT_TRUE(matricesNear(lhs, PF, 0, 1e-6 * scale)) << rep.name();
      ++checked;
    }
    EXPECT_GE(checked, 4) << rep.name();
  }
}

TEST_P(ArmInCoordinates, RepresentationSingularityIsReportedNotADynamicsFailure) {
  const Eigen::VectorXd q = robot_.nominal_q, qd = Eigen::VectorXd::Constant(model_->nv(), 0.3);
  const SimTK::State s = stateAt(*model_, q, qd);
  OperationalSpaceModel basic = osmAt(*model_, s, point_);
  OperationalPoint locked = point_;
  locked.R_BT = basic.task.R_BL;  // R_TL = I: ZYZ gimbal lock
  basic = osmAt(*model_, s, locked);
  ASSERT_FALSE(basic.singular);
  const InvarianceReport report = checkRepresentationInvariance(basic, locked, qd);
  for (const auto& row : report.rows) {
    if (row.representation == "euler-zyz") {
      EXPECT_TRUE(row.representation_singular);
      EXPECT_EQ(row.status(), "representation-singular");
    } else {
      EXPECT_FALSE(row.representation_singular) << row.representation;
      EXPECT_EQ(row.status(), "ok") << row.representation;
    }
    EXPECT_FALSE(row.dynamics_singular);
  }
  EXPECT_TRUE(report.passed());
  TaskCoordinates tc;
  computeTaskCoordinates(basic, locked, qd, OrientationRepresentation(OrientationKind::EulerZYZ), tc);
  EXPECT_FALSE(tc.Lambda.has_value());
  EXPECT_FALSE(tc.E.has_value());
  EXPECT_TRUE(tc.E_plus.allFinite());
  EXPECT_LT(tc.margin, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Shipped, ArmInCoordinates,
                         ::testing::Values(Arm{"puma560", "full"}, Arm{"stanford_arm", "full"},
                                           Arm{"panda", "full"}, Arm{"puma560", "orientation"},
                                           Arm{"panda", "orientation"}),
                         [](const auto& p) { return std::string(p.param.name) + "_" + p.param.task; });

TEST(TaskCoordinates, NonRedundantArmKineticEnergyMatchesJointSpace) {
  const auto robot = shipped("puma560");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  RandomConfigurations rnd;
  const OperationalPoint point = pointOn(robot.tip);
  for (int k = 0; k < 10; ++k) {
    const Eigen::VectorXd q = rnd.q(model), qd = rnd.qdot(model);
    const SimTK::State s = stateAt(model, q, qd);
    const OperationalSpaceModel basic = osmAt(model, s, point);
    if (basic.singular) continue;
    const InvarianceReport r = checkRepresentationInvariance(basic, point, qd);
    EXPECT_TRUE(r.non_redundant);
    EXPECT_TRUE(r.joint_vs_task_energy.passed()) << r.joint_vs_task_energy.residual;
    EXPECT_TRUE(r.passed());
  }
}

TEST(TaskCoordinates, PlanarArmsHaveNoOrientationToDescribe) {
  // A planar arm's 6-D task is rank deficient: the check says dynamics-singular, not failed.
  for (const char* name : {"planar_2r", "planar_3r"}) {
    const auto robot = shipped(name);
    const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
    const OperationalPoint point = pointOn(robot.tip);
    const Eigen::VectorXd qd = Eigen::VectorXd::Constant(model.nv(), 0.5);
    const SimTK::State s = stateAt(model, robot.nominal_q, qd);
    const OperationalSpaceModel basic = osmAt(model, s, point);
    ASSERT_TRUE(basic.singular);
    const InvarianceReport r = checkRepresentationInvariance(basic, point, qd);
    for (const auto& row : r.rows) {
      EXPECT_TRUE(row.dynamics_singular) << name << " " << row.representation;
      // A rotation about z alone is also a ZYZ gimbal lock; that is reported first.
      EXPECT_EQ(row.status(), row.representation == "euler-zyz" ? "representation-singular" : "dynamics-singular")
          << name << " " << row.representation;
    }
    EXPECT_TRUE(r.passed());
  }
}

TEST(TaskCoordinates, TaskWithoutAllRotationRowsIsRejected) {
  const auto robot = shipped("panda");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const SimTK::State s = stateAt(model, robot.nominal_q);
  for (const char* task : {"position", "vx,vy,wz", "wz,wy,wx"}) {
    const OperationalPoint point = pointOn(robot.tip, Eigen::Vector3d::Zero(), TaskSelection::parse(task));
    const OperationalSpaceModel basic = osmAt(model, s, point);
    TaskCoordinates tc;
    EXPECT_THROW(computeTaskCoordinates(basic, point, Eigen::VectorXd::Zero(model.nv()),
                                        OrientationRepresentation(OrientationKind::Quaternion), tc),
                 std::invalid_argument)
        << task;
  }
}

TEST(TaskCoordinates, ForceMapsAreEquationEightBothWays) {
  const auto robot = shipped("panda");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const Eigen::VectorXd qd = Eigen::VectorXd::Constant(model.nv(), 0.2);
  // Off the nominal pose, whose flange points straight down (a ZYZ gimbal lock).
  const Eigen::VectorXd q = robot.nominal_q + Eigen::VectorXd::LinSpaced(model.nq(), 0.1, 0.4);
  const SimTK::State s = stateAt(model, q, qd);
  const OperationalPoint point = pointOn(robot.tip);
  const OperationalSpaceModel basic = osmAt(model, s, point);
  Eigen::VectorXd F_o(6);
  F_o << 3, -1, 2, 0.5, -0.2, 0.1;
  for (const auto& rep : OrientationRepresentation::all()) {
    TaskCoordinates tc;
    computeTaskCoordinates(basic, point, qd, rep, tc);
    ASSERT_TRUE(tc.E && tc.J) << rep.name();
    const Eigen::VectorXd F = coordinateForceFromBasicForce(tc.E_plus, F_o);
    EXPECT_TRUE(matricesNear(basicForceFromCoordinateForce(*tc.E, F), F_o, 1e-14)) << rep.name();
    // The same joint torques either way: J_x^T F = J_o^T F_o.
    EXPECT_TRUE(matricesNear(tc.J->transpose() * F, basic.task.J.transpose() * F_o, 1e-13)) << rep.name();
    // Position rows are untouched (E = I there).
    EXPECT_TRUE(matricesNear(F.head<3>(), F_o.head<3>(), 0, 0)) << rep.name();
  }
}

}  // namespace
}  // namespace opspace::test
