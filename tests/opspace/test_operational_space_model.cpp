// The operational-space model: closed forms, identities, eq. (22) against Simbody's forward
// dynamics, a second route to Jbar, task subsets and frames, and singular configurations.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

#include <opspace/compute.hpp>
#include <opspace/model.hpp>
#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

RobotModel shipped(const std::string& name, const ModelOptions& options = {}) {
  return RobotModel::fromUrdfFile(systemsDirectory() + "/models/" + name + ".urdf", options);
}

// ---------------------------------------------------------------- closed-form planar 2R
// systems/models/planar_2r.urdf: l1 = 1, l2 = 0.8, m1 = 2, m2 = 1.5, uniform bars of 0.05 m
// square section, COM at mid-length.
struct Planar2R {
  double l1 = 1.0, l2 = 0.8, m1 = 2.0, m2 = 1.5, w = 0.05;
  double lc1() const { return l1 / 2; }
  double lc2() const { return l2 / 2; }
  double I1() const { return m1 * (l1 * l1 + w * w) / 12; }
  double I2() const { return m2 * (l2 * l2 + w * w) / 12; }
  Eigen::Matrix2d A(double q2) const {
    const double c2 = std::cos(q2);
    Eigen::Matrix2d A;
    A(0, 0) = I1() + m1 * lc1() * lc1() + I2() + m2 * (l1 * l1 + lc2() * lc2() + 2 * l1 * lc2() * c2);
    A(0, 1) = A(1, 0) = I2() + m2 * (lc2() * lc2() + l1 * lc2() * c2);
    A(1, 1) = I2() + m2 * lc2() * lc2();
    return A;
  }
  Eigen::Matrix2d J(double q1, double q2) const {
    Eigen::Matrix2d J;
    J << -l1 * std::sin(q1) - l2 * std::sin(q1 + q2), -l2 * std::sin(q1 + q2),
        l1 * std::cos(q1) + l2 * std::cos(q1 + q2), l2 * std::cos(q1 + q2);
    return J;
  }
  Eigen::Vector2d b(double q2, double qd1, double qd2) const {
    const double h = m2 * l1 * lc2() * std::sin(q2);
    return {-h * (2 * qd1 * qd2 + qd2 * qd2), h * qd1 * qd1};
  }
  Eigen::Vector2d Jdot_qdot(double q1, double q2, double qd1, double qd2) const {
    const double s = qd1 + qd2;
    return {-l1 * std::cos(q1) * qd1 * qd1 - l2 * std::cos(q1 + q2) * s * s,
            -l1 * std::sin(q1) * qd1 * qd1 - l2 * std::sin(q1 + q2) * s * s};
  }
  // Gravity g0 along -y of the base (the arm's plane is vertical then).
  Eigen::Vector2d g(double q1, double q2, double g0) const {
    return {(m1 * lc1() + m2 * l1) * g0 * std::cos(q1) + m2 * lc2() * g0 * std::cos(q1 + q2),
            m2 * lc2() * g0 * std::cos(q1 + q2)};
  }
};

TEST(Planar2R, LambdaMuPMatchClosedForm) {
  ModelOptions options;
  options.gravity = Eigen::Vector3d(0, -9.81, 0);
  const RobotModel model = shipped("planar_2r", options);
  const Planar2R arm;
  RandomConfigurations rnd;
  for (int k = 0; k < 10; ++k) {
    const double q1 = rnd.uniform(-3, 3), q2 = rnd.uniform(0.2, 2.8) * (k % 2 ? 1 : -1);
    const double qd1 = rnd.uniform(-2, 2), qd2 = rnd.uniform(-2, 2);
    const auto osm = osmAt(model, stateAt(model, Eigen::Vector2d(q1, q2), Eigen::Vector2d(qd1, qd2)),
                           pointOn("tip", Eigen::Vector3d::Zero(), TaskSelection::parse("vx,vy")));
    ASSERT_FALSE(osm.singular);
    const Eigen::Matrix2d J = arm.J(q1, q2);
    const Eigen::Matrix2d Jinv = J.inverse();  // closed-form 2x2 inverse, well conditioned here
    const Eigen::Matrix2d Lambda = Jinv.transpose() * arm.A(q2) * Jinv;  // eq. (2)
    const Eigen::Vector2d mu =
        Jinv.transpose() * arm.b(q2, qd1, qd2) - Lambda * arm.Jdot_qdot(q1, q2, qd1, qd2);
    const Eigen::Vector2d p = Jinv.transpose() * arm.g(q1, q2, 9.81);
    const double cond = J.norm() * Jinv.norm();
    EXPECT_TRUE(matricesNear(osm.joint.A, arm.A(q2), roundoff(2)));
    EXPECT_TRUE(matricesNear(osm.task.J, J, roundoff(2)));
    EXPECT_TRUE(matricesNear(*osm.Lambda, Lambda, roundoff(2, cond * cond)));
    EXPECT_TRUE(matricesNear(*osm.mu, mu, roundoff(2, cond * cond), 1e-14));
    EXPECT_TRUE(matricesNear(*osm.p, p, roundoff(2, cond * cond)));
  }
}

TEST(Planar2R, StretchedArmIsSingularWithoutNaN) {
  const RobotModel model = shipped("planar_2r");
  for (double q2 : {0.0, 1e-9, -1e-9}) {
    const auto osm = osmAt(model, stateAt(model, Eigen::Vector2d(0.3, q2)),
                           pointOn("tip", Eigen::Vector3d::Zero(), TaskSelection::parse("vx,vy")));
    EXPECT_TRUE(osm.singular) << "q2 = " << q2;
    EXPECT_EQ(osm.rank, 1);
    EXPECT_FALSE(osm.Lambda.has_value());
    EXPECT_FALSE(osm.Jbar.has_value());
    EXPECT_FALSE(osm.mu.has_value());
    EXPECT_TRUE(osm.Lambda_inv.allFinite());
    EXPECT_TRUE(osm.Lambda_inv_eigenvalues.allFinite());
    EXPECT_FALSE(std::isnan(osm.cond_Lambda_inv));
    // Near-zero eigenvalue against the closed form: l_min / l_max ~ (l1 l2 sin q2)^2 scale.
    EXPECT_LE(osm.Lambda_inv_eigenvalues(0), 1e-8 * osm.Lambda_inv_eigenvalues(1));
  }
  // Just outside the tolerance the model is regular again.
  const auto osm = osmAt(model, stateAt(model, Eigen::Vector2d(0.3, 1e-2)),
                         pointOn("tip", Eigen::Vector3d::Zero(), TaskSelection::parse("vx,vy")));
  EXPECT_FALSE(osm.singular);
  EXPECT_TRUE(osm.Lambda->allFinite());
}

// ---------------------------------------------------------------- identities, all robots
struct Case {
  std::string robot, tip;
  std::string task;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.robot << " " << c.tip << " " << c.task; }

class Identities : public ::testing::TestWithParam<Case> {};

TEST_P(Identities, HoldAcrossSeededConfigurations) {
  const Case c = GetParam();
  const RobotModel model = shipped(c.robot);
  const OperationalPoint point = pointOn(c.tip, {0.01, 0.02, 0.03}, TaskSelection::parse(c.task));
  RandomConfigurations rnd;
  int checked = 0;
  for (const Eigen::VectorXd& q : rnd.sweep(model, 12)) {
    const SimTK::State s = stateAt(model, q, rnd.qdot(model));
    const auto osm = osmAt(model, s, point);
    if (osm.singular || osm.cond_Lambda_inv > 1e8) continue;  // singular cases tested apart
    ++checked;
    const Eigen::MatrixXd& J = osm.task.J;
    const Eigen::MatrixXd& L = *osm.Lambda;
    const Eigen::MatrixXd& NT = *osm.N_T;
    const int m = static_cast<int>(J.rows()), n = static_cast<int>(J.cols());
    const double tol = roundoff(n, osm.cond_Lambda_inv);
    SCOPED_TRACE("seed " + std::to_string(rnd.seed()) + ", cond " + std::to_string(osm.cond_Lambda_inv));
    EXPECT_TRUE(matricesNear(J * *osm.Jbar, Eigen::MatrixXd::Identity(m, m), 0, tol));  // J Jbar = I
    EXPECT_TRUE(matricesNear(NT * NT, NT, 0, tol * std::max(1.0, NT.norm())));         // N^2 = N
    const Eigen::MatrixXd Ainv_NT = osm.joint.A.llt().solve(NT);
    EXPECT_TRUE(matricesNear(J * Ainv_NT, Eigen::MatrixXd::Zero(m, n), 0,
                             tol * (J * osm.joint.A.llt().solve(Eigen::MatrixXd::Identity(n, n))).norm()));
    EXPECT_TRUE(matricesNear(L, L.transpose(), 0, kEps * L.norm()));                   // symmetric
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(L).eigenvalues()(0), 0.0);  // PD
    EXPECT_TRUE(matricesNear(L * osm.Lambda_inv, Eigen::MatrixXd::Identity(m, m), 0, tol));
  }
  EXPECT_GE(checked, 6) << "too few regular configurations to be meaningful";
}

TEST_P(Identities, TaskDynamicsMatchSimbodyForwardDynamics) {
  // eq. (22): Lambda xdd + mu + p = F when Gamma = J^T F, with xdd = J qdd + Jdot qdot and qdd
  // from Simbody's O(n) articulated-body forward dynamics (a different algorithm from ours).
  const Case c = GetParam();
  const RobotModel model = shipped(c.robot);
  const OperationalPoint point = pointOn(c.tip, {0.01, 0.02, 0.03}, TaskSelection::parse(c.task));
  RandomConfigurations rnd;
  for (int k = 0; k < 6; ++k) {
    // q̇ before q: a call's arguments are evaluated in no fixed order, and these are the draws gcc made.
    const Eigen::VectorXd drawn_qd = rnd.qdot(model, 1.5);
    const Eigen::VectorXd drawn_q = rnd.q(model);
    SimTK::State s = stateAt(model, drawn_q, drawn_qd);
    const auto osm = osmAt(model, s, point);
    if (osm.singular || osm.cond_Lambda_inv > 1e8) continue;
    Eigen::VectorXd F(point.task.size());
    for (int i = 0; i < F.size(); ++i) F(i) = rnd.uniform(-20, 20);
    model.setJointForces(s, osm.task.J.transpose() * F);
    model.system().realize(s, SimTK::Stage::Acceleration);
    const Eigen::VectorXd xdd = osm.task.J * model.qddot(s) + osm.task.Jdot_qdot;
    const Eigen::VectorXd lhs = *osm.Lambda * xdd + *osm.mu + *osm.p;
    const double scale = F.cwiseAbs().maxCoeff() + osm.p->cwiseAbs().maxCoeff();
    EXPECT_TRUE(matricesNear(lhs, F, 0, roundoff(model.nv(), osm.cond_Lambda_inv) * scale))
        << "seed " << rnd.seed();
  }
}

TEST_P(Identities, JbarIsTheInertiaWeightedPseudoInverse) {
  // Second route: Jbar = A^-1/2 (J A^-1/2)^+ through an SVD (minimum kinetic energy solution).
  const Case c = GetParam();
  const RobotModel model = shipped(c.robot);
  const OperationalPoint point = pointOn(c.tip, {0.01, 0.02, 0.03}, TaskSelection::parse(c.task));
  RandomConfigurations rnd;
  for (int k = 0; k < 5; ++k) {
    const auto osm = osmAt(model, stateAt(model, rnd.q(model)), point);
    if (osm.singular || osm.cond_Lambda_inv > 1e8) continue;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(osm.joint.A);
    const Eigen::MatrixXd A_inv_sqrt =
        eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() *
        eig.eigenvectors().transpose();
    const Eigen::MatrixXd B = osm.task.J * A_inv_sqrt;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(B, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::MatrixXd B_pinv = svd.matrixV() * svd.singularValues().cwiseInverse().asDiagonal() *
                                   svd.matrixU().transpose();
    EXPECT_TRUE(matricesNear(*osm.Jbar, A_inv_sqrt * B_pinv, roundoff(model.nv(), osm.cond_Lambda_inv)))
        << "seed " << rnd.seed();
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllShipped, Identities,
    ::testing::Values(Case{"puma560", "link6", "full"}, Case{"puma560", "link6", "position"},
                      Case{"stanford_arm", "tool", "full"}, Case{"panda", "panda_link8", "full"},
                      Case{"panda", "panda_link8", "position"}, Case{"panda", "panda_link8", "vx,vz,wy"},
                      Case{"planar_2r", "tip", "vx,vy"}, Case{"planar_3r", "tip", "planar"},
                      Case{"planar_3r", "tip", "vx,vy"}),
    [](const auto& p) {
      std::string name = p.param.task;
      for (char& ch : name) if (ch == ',') ch = '_';
      return p.param.robot + "_" + name;
    });

// ---------------------------------------------------------------- task subsets and frames
TEST(TaskSubsets, PositionTaskIsTheBlockOfTheFullInverse) {
  const RobotModel model = shipped("panda");
  RandomConfigurations rnd;
  const SimTK::State s = stateAt(model, rnd.q(model));
  const auto full = osmAt(model, s, pointOn("panda_link8"));
  const auto pos = osmAt(model, s, pointOn("panda_link8", Eigen::Vector3d::Zero(), TaskSelection::position()));
  EXPECT_TRUE(matricesNear(pos.Lambda_inv, full.Lambda_inv.topLeftCorner(3, 3), 1e-15));
  // But Lambda_pos is NOT the block of Lambda_full (the rotational rows are free).
  EXPECT_FALSE(matricesNear(*pos.Lambda, full.Lambda->topLeftCorner(3, 3), 1e-6));
}

TEST(TaskSubsets, RotatedTaskFrameRotatesLambda) {
  const RobotModel model = shipped("puma560");
  RandomConfigurations rnd;
  const SimTK::State s = stateAt(model, model.upperLimits().cwiseMin(Eigen::VectorXd::Constant(6, 0.5)));
  OperationalPoint base = pointOn("link6"), rotated = base;
  rotated.R_BT = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  const auto a = osmAt(model, s, base), b = osmAt(model, s, rotated);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(6, 6);
  R.topLeftCorner<3, 3>() = rotated.R_BT.transpose();
  R.bottomRightCorner<3, 3>() = rotated.R_BT.transpose();
  EXPECT_TRUE(matricesNear(*b.Lambda, R * *a.Lambda * R.transpose(), 1e-12));
  EXPECT_TRUE(matricesNear(*b.p, R * *a.p, 1e-12, 1e-12));
}

TEST(TaskSubsets, SelectionParsing) {
  EXPECT_EQ(TaskSelection::parse("planar").rows, (std::vector<int>{0, 1, 5}));
  EXPECT_EQ(TaskSelection::parse("wz,vx").rows, (std::vector<int>{5, 0}));
  EXPECT_THROW(TaskSelection::parse("vx,vx"), std::invalid_argument);
  EXPECT_THROW(TaskSelection::parse("sideways"), std::invalid_argument);
  EXPECT_THROW(TaskSelection::fromRows({}), std::invalid_argument);
}

// ---------------------------------------------------------------- singularities and policies
TEST(Singularities, PumaWristAtAndNearSingular) {
  const RobotModel model = shipped("puma560");
  for (double q5 : {0.0, 1e-6, -1e-7}) {
    Eigen::VectorXd q(6);
    q << 0.3, -0.6, 0.9, 0.4, q5, -0.2;
    const auto osm = osmAt(model, stateAt(model, q, Eigen::VectorXd::Constant(6, 0.3)), pointOn("link6"));
    EXPECT_TRUE(osm.singular) << "q5 = " << q5;
    EXPECT_EQ(osm.rank, 5);
    EXPECT_TRUE(osm.Lambda_inv.allFinite());
    EXPECT_TRUE(osm.Lambda_inv_eigenvalues.allFinite());
    EXPECT_FALSE(osm.Lambda.has_value());
    EXPECT_NEAR(osm.det_JJT, 0.0, 1e-10);
  }
}

TEST(Singularities, TruncateAndDampPoliciesGiveFiniteModels) {
  const RobotModel model = shipped("puma560");
  Eigen::VectorXd q(6);
  q << 0.3, -0.6, 0.9, 0.4, 0.0, -0.2;
  const SimTK::State s = stateAt(model, q, Eigen::VectorXd::Constant(6, 0.3));
  OperationalSpaceOptions truncate, damp;
  truncate.inverse = RegularizedInverse::truncate();
  damp.inverse = RegularizedInverse::damp(1e-3);
  const auto t = osmAt(model, s, pointOn("link6"), truncate);
  const auto d = osmAt(model, s, pointOn("link6"), damp);
  for (const auto* osm : {&t, &d}) {
    ASSERT_TRUE(osm->Lambda.has_value());
    EXPECT_TRUE(osm->singular);
    EXPECT_TRUE(osm->Lambda->allFinite());
    EXPECT_TRUE(osm->Jbar->allFinite());
    EXPECT_TRUE(osm->mu->allFinite());
    EXPECT_TRUE(osm->p->allFinite());
    EXPECT_TRUE(osm->N_T->allFinite());
  }
  // Truncation: J Jbar = Lambda^-1 Lambda is the orthogonal projector on the regular subspace.
  const Eigen::MatrixXd P = t.task.J * *t.Jbar;
  EXPECT_TRUE(matricesNear(P * P, P, 0, 1e-9));
  EXPECT_NEAR(P.trace(), 5.0, 1e-9);
  // The truncated Lambda has exactly one zero eigenvalue; the damped one none.
  EXPECT_NEAR((*t.Lambda_eigenvalues)(0), 0.0, 1e-9 * (*t.Lambda_eigenvalues)(5));
  EXPECT_GT((*d.Lambda_eigenvalues)(0), 0.0);
}

TEST(Singularities, TaskLargerThanTheArmIsSingular) {
  const RobotModel model = shipped("planar_2r");
  const auto osm = osmAt(model, stateAt(model, Eigen::Vector2d(0.3, 0.9)), pointOn("tip"));
  EXPECT_TRUE(osm.singular);
  EXPECT_EQ(osm.rank, 2);
  EXPECT_TRUE(std::isinf(osm.cond_Lambda_inv) || osm.cond_Lambda_inv > 1e8);
}

TEST(Preconditions, StateBelowVelocityStageThrows) {
  const RobotModel model = shipped("planar_2r");
  SimTK::State s = model.defaultState();
  model.system().realize(s, SimTK::Stage::Position);
  OperationalSpaceModel osm;
  try {
    computeOperationalSpaceModel(model, s, pointOn("tip"), {}, osm);
    FAIL();
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("Stage::Velocity"), std::string::npos) << e.what();
  }
}

// A point mass on the joint axis: the loader accepts it (the link has mass), but A = 0 at every
// configuration. The computation says so (Singular) instead of returning NaN. (A joint that
// carries no mass at all is refused earlier, by the loader: UrdfErrors.AJointThatMovesOnlyMasslessLinks.)
TEST(Preconditions, MassOnTheAxisWithoutInertiaIsReportedNotNaN) {
  const std::string xml =
      "<robot name=\"r\"><link name=\"base\"/><link name=\"l1\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>"
      "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/>"
      "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>";
  const RobotModel model = RobotModel::fromUrdfString(xml, "on_axis");
  OperationalSpaceModel osm;
  EXPECT_THROW(computeOperationalSpaceModel(model, stateAt(model, Eigen::VectorXd::Zero(1)),
                                            pointOn("l1", {1, 0, 0}, TaskSelection::parse("vy")), {}, osm),
               Singular);
}

// ---------------------------------------------------------------- masses spread over 1e9
// A spatial 3R arm whose links weigh 1e6 kg, 1 kg and 1e-3 kg. At a regular pose Lambda^-1's
// eigenvalues differ by more than 1/relative_tolerance (the heavy link makes one direction very
// heavy, not singular), so the eigenvalue test alone (the named wrong implementation below)
// called it singular while det(J J^T) is of order 0.1. The scale-aware test reports full rank,
// and Lambda agrees with an independent long-double inverse. At the stretched elbow the same
// arm is still singular.
std::string spreadMassArm() {
  auto inertial = [](double m, const char* com) {
    const std::string I = std::to_string(0.01 * m);
    return "<inertial><origin xyz=\"" + std::string(com) + "\"/><mass value=\"" + std::to_string(m) +
           "\"/><inertia ixx=\"" + I + "\" ixy=\"0\" ixz=\"0\" iyy=\"" + I + "\" iyz=\"0\" izz=\"" + I + "\"/></inertial>";
  };
  auto joint = [](const char* name, const char* parent, const char* child, const char* xyz, const char* axis) {
    return std::string("<joint name=\"") + name + "\" type=\"revolute\"><parent link=\"" + parent + "\"/><child link=\"" +
           child + "\"/><origin xyz=\"" + xyz + "\"/><axis xyz=\"" + axis +
           "\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>";
  };
  return "<robot name=\"spread\"><link name=\"base\"/><link name=\"l1\">" + inertial(1e6, "0.05 0 0.15") +
         "</link><link name=\"l2\">" + inertial(1.0, "0 0 0.2") + "</link><link name=\"l3\">" + inertial(1e-3, "0 0 0.15") +
         "</link>" + joint("j1", "base", "l1", "0 0 0", "0 0 1") + joint("j2", "l1", "l2", "0 0 0.3", "0 1 0") +
         joint("j3", "l2", "l3", "0 0 0.4", "0 1 0") + "</robot>";
}

// The kinematic side of the scale-aware test must never turn a singularity into a regular pose.
// The named wrong implementation: J scaled to unit rows (and columns) before its rank is taken.
// At the planar 2R folded or stretched with q1 = 0 or pi/2, the singular direction is a task
// axis, so one row of J nearly vanishes; scaled up to unit length it looks independent, and that
// version reported these poses regular with (sigma_2/sigma_1)^2 = 0.04 to 0.81 (caught in
// review). J as it is keeps them singular, on both routes.
TEST(Singularities, AxisAlignedSingularitiesStaySingular) {
  const RobotModel model = shipped("planar_2r");
  const OperationalPoint tip = pointOn("tip", Eigen::Vector3d::Zero(), TaskSelection::parse("vx,vy"));
  const Model api = Model::referencing(model, {tip});
  Data data(api);
  for (double q1 : {0.0, M_PI / 2})
    for (double q2 : {1e-9, 1e-6, M_PI, M_PI - 1e-6, 0.0}) {
      const Eigen::Vector2d q(q1, q2);
      const auto osm = osmAt(model, stateAt(model, q), tip);
      EXPECT_TRUE(osm.singular) << "q = " << q.transpose();
      EXPECT_EQ(osm.rank, 1) << "q = " << q.transpose();
      EXPECT_FALSE(osm.Lambda.has_value());
      compute(api, data, q, Eigen::Vector2d::Zero());
      EXPECT_TRUE(data.result().singular) << "kernel route, q = " << q.transpose();
      // The mutation: unit rows make the vanishing row look independent.
      Eigen::MatrixXd S = osm.task.J;
      for (Eigen::Index i = 0; i < S.rows(); ++i)
        if (S.row(i).norm() > 0) S.row(i).normalize();
      const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(S).singularValues();
      if (q2 != 0.0 && std::abs(q2 - M_PI) > 0) {
        EXPECT_GT(std::pow(sv(1) / sv(0), 2), std::sqrt(OperationalSpaceOptions{}.relative_tolerance))
            << "the named wrong implementation no longer fails here, q = " << q.transpose();
      }
    }
}

TEST(Singularities, MassesSpreadOver1e9AreNotASingularity) {
  const RobotModel model = RobotModel::fromUrdfString(spreadMassArm(), "spread.urdf");
  const OperationalPoint tip = pointOn("l3", {0, 0, 0.3}, TaskSelection::parse("position"));
  const Eigen::Vector3d q(0.3, 0.7, 0.9);
  const auto osm = osmAt(model, stateAt(model, q), tip);
  const Eigen::VectorXd& ev = osm.Lambda_inv_eigenvalues;
  // The named wrong implementation: the eigenvalue test alone. It calls this pose singular.
  const OperationalSpaceOptions defaults;
  ASSERT_LE(ev(0), defaults.relative_tolerance * ev(2)) << "the arm no longer spreads Lambda^-1 enough to test this";
  EXPECT_GT(osm.det_JJT, 1e-3);  // (0.0027; the arm is 0.7 m long, and det J is a volume)
  EXPECT_FALSE(osm.singular);
  EXPECT_EQ(osm.rank, 3);
  ASSERT_TRUE(osm.Lambda.has_value());
  // Independent route: Lambda = (J A^-1 J^T)^-1 in long double with full-pivot LU.
  using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const MatL A = osm.joint.A.cast<long double>(), J = osm.task.J.cast<long double>();
  const MatL Li = J * A.fullPivLu().solve(J.transpose());
  const Eigen::MatrixXd Lambda_ref = Li.fullPivLu().inverse().cast<double>();
  EXPECT_LE((*osm.Lambda - Lambda_ref).norm(), 1e-6 * Lambda_ref.norm());
  EXPECT_TRUE(matricesNear(osm.task.J * *osm.Jbar, Eigen::Matrix3d::Identity(), 0, 1e-6));
  // The kernel route (the Model API) reports the same.
  const Model api = Model::fromUrdfString(spreadMassArm(), "spread.urdf", {tip});
  ASSERT_EQ(api.route(), ModelRoute::Kernel) << api.fallbackReason();
  Data data(api);
  compute(api, data, q, Eigen::Vector3d::Zero());
  EXPECT_FALSE(data.result().singular);
  ASSERT_TRUE(data.result().Lambda.has_value());
  EXPECT_LE((*data.result().Lambda - Lambda_ref).norm(), 1e-6 * Lambda_ref.norm());
  // At the stretched elbow (q3 = 0: j2 and j3 move the point along one line) it is singular.
  const auto stretched = osmAt(model, stateAt(model, Eigen::Vector3d(0.3, 0.7, 0.0)), tip);
  EXPECT_TRUE(stretched.singular);
  EXPECT_EQ(stretched.rank, 2);
  EXPECT_FALSE(stretched.Lambda.has_value());
}

}  // namespace
}  // namespace opspace::test
