// The numeric singularity factor of any robot (#20 item 2; toolkit/dynamics/numeric_singularities):
//   dJ/dq_k in closed form (KinematicTree::jacobianDerivatives) against central differences of
//   the tree's J and, summed along qdot, against Jdot qdot of the recursive velocity pass, on
//   seeded random chains (revolute, prismatic, welded links), a branched tree and the shipped
//   arms; a named wrong derivative (axes that do not turn with the joints that carry them)
//   fails the same check;
//   the factor's J against Simbody's task Jacobian (rows, point, rotated task frame), |s| against
//   Simbody's sigma_min, det J = constant * s, its gradient against central differences;
//   its zeros against closed forms written elsewhere: the UR-style arm's literature det J
//   (sin(wrist_2) = 0, sin(elbow) = 0) and the shipped PUMA's and Panda's analytic factors,
//   with gradients parallel to theirs on the singular sets;
//   the sign along a path: the Panda's 6-D flange task (redundant) through its stretched-elbow
//   singularity changes sign when followed, once and linearly (evaluate() alone cannot: it is
//   +sigma_min for a redundant task); the latched pair's smooth factor against differences;
//   bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <random>

#include <opspace/dynamics/kinematic_tree.hpp>
#include <opspace/dynamics/numeric_singularities.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/model/random_chain.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/systems/shipped_singularities.hpp>
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

RobotModel shipped(const std::string& name) { return RobotModel::fromUrdfFile(findShippedRobot(name).urdf_path); }
RobotModel urStyle() { return RobotModel::fromUrdfFile(std::string(OPSPACE_TEST_DATA) + "/ur_style_6dof.urdf"); }

// Two arms on one base; the point is on the first.
const char* kBranched = R"(<robot name="branched">
  <link name="base"><inertial><mass value="2"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="a1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0.1 0 0.2" rpy="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l1"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="a2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0" rpy="0 0.4 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="l2"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="a3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.2 0.1 0" rpy="0 0 0.7"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l3"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="b1" type="revolute"><parent link="base"/><child link="m1"/><origin xyz="-0.1 0 0.2"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="m1"><inertial><origin xyz="0 0.1 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="b2" type="revolute"><parent link="m1"/><child link="m2"/><origin xyz="0 0.3 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="m2"><inertial><origin xyz="0 0.1 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>)";

// The worst difference between the closed-form dJ/dq_k and central differences of J, relative
// to max(1, |dJ|). `wrong`: the named mutation, dJ with the axes of the joints carried by k
// held fixed (only the point moves), i.e. the derivative of a Jacobian whose axes never turn.
double derivativeError(const KinematicTree& tree, int body, const Eigen::Vector3d& p, const Eigen::VectorXd& q,
                       bool wrong = false) {
  KinematicTree::Pose pose;
  tree.forwardKinematics(q, pose);
  std::vector<Eigen::MatrixXd> dJ;
  tree.jacobianDerivatives(pose, body, p, dJ);
  if (wrong) {
    Eigen::MatrixXd J;
    tree.jacobian(pose, body, p, J);
    for (int k = 0; k < tree.nq(); ++k) {
      dJ[static_cast<size_t>(k)].setZero();
      for (int i = 0; i < tree.nq(); ++i)  // revolute columns: a_i x dP/dq_k only
        if (J.block<3, 1>(3, i).norm() > 0)
          dJ[static_cast<size_t>(k)].block<3, 1>(0, i) = J.block<3, 1>(3, i).cross(J.block<3, 1>(0, k));
    }
  }
  double worst = 0;
  const double h = 1e-6;
  for (int k = 0; k < tree.nq(); ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(k) += h;
    qm(k) -= h;
    KinematicTree::Pose pp, pm;
    tree.forwardKinematics(qp, pp);
    tree.forwardKinematics(qm, pm);
    Eigen::MatrixXd Jp, Jm;
    tree.jacobian(pp, body, p, Jp);
    tree.jacobian(pm, body, p, Jm);
    const Eigen::MatrixXd fd = (Jp - Jm) / (2 * h);
    worst = std::max(worst, (fd - dJ[static_cast<size_t>(k)]).cwiseAbs().maxCoeff() / std::max(1.0, fd.cwiseAbs().maxCoeff()));
  }
  return worst;
}

// Jdot qdot = sum_k (dJ/dq_k qdot_k) qdot against the recursive acceleration pass.
double jdotError(const KinematicTree& tree, int body, const Eigen::Vector3d& p, const Eigen::VectorXd& q,
                 const Eigen::VectorXd& qdot) {
  KinematicTree::Pose pose;
  tree.forwardKinematics(q, pose);
  std::vector<Eigen::MatrixXd> dJ;
  tree.jacobianDerivatives(pose, body, p, dJ);
  Eigen::MatrixXd Jdot = Eigen::MatrixXd::Zero(6, tree.nq());
  for (int k = 0; k < tree.nq(); ++k) Jdot += dJ[static_cast<size_t>(k)] * qdot(k);
  KinematicTree::Motion m;
  tree.motion(pose, qdot, m);
  const Eigen::Matrix<double, 6, 1> ref = tree.jdotQdot(pose, m, body, p);
  return (Jdot * qdot - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff());
}

TEST(NumericSingularities, JacobianDerivativesAgreeWithDifferencesAndTheVelocityPass) {
  RandomConfigurations rc;
  std::mt19937 rng(rc.seed());
  std::vector<std::pair<RobotModel, std::string>> robots;
  for (int n : {3, 5, 7}) robots.emplace_back(RobotModel::fromUrdfString(randomChainUrdf(n, rng), "chain"), "tip");
  robots.emplace_back(RobotModel::fromUrdfString(kBranched, "branched"), "l3");
  robots.emplace_back(shipped("puma560"), "link6");
  robots.emplace_back(shipped("stanford_arm"), "tool");
  robots.emplace_back(shipped("panda"), "panda_link8");
  robots.emplace_back(urStyle(), "tool0");
  for (const auto& [model, link] : robots) {
    const KinematicTree tree = KinematicTree::compile(model);
    Eigen::Matrix3d R;
    Eigen::Vector3d p0;
    const int body = tree.body(link, &R, &p0);
    const Eigen::Vector3d p = p0 + R * Eigen::Vector3d(0.03, -0.02, 0.05);
    double worst = 0, worst_jdot = 0, wrong = 0;
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = rc.q(model), qdot = rc.qdot(model);
      worst = std::max(worst, derivativeError(tree, body, p, q));
      worst_jdot = std::max(worst_jdot, jdotError(tree, body, p, q, qdot));
      wrong = std::max(wrong, derivativeError(tree, body, p, q, true));
    }
    EXPECT_LT(worst, 1e-7) << model.name();
    EXPECT_LT(worst_jdot, 1e-10) << model.name();
    EXPECT_GT(wrong, 1e-2) << model.name() << ": the check does not see axes that fail to turn";
  }
}

// At random q, and near the folded and stretched configurations: J, |s|, det J and the gradient
// (not at an exact singularity, where the sign of det J, and so of the gradient, is a convention).
TEST(NumericSingularities, FactorAgreesWithSimbodysJacobianAndDifferences) {
  RandomConfigurations rc;
  struct Case {
    RobotModel model;
    OperationalPoint point;
  };
  OperationalPoint rotated = pointOn("link6", Eigen::Vector3d(0, 0, 0.1), TaskSelection::parse("vx,vz,wx,wy"));
  rotated.R_BT = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  std::vector<Case> cases;
  cases.push_back({shipped("puma560"), pointOn("link6", Eigen::Vector3d(0, 0, 0.1))});
  cases.push_back({shipped("puma560"), rotated});
  cases.push_back({shipped("stanford_arm"), pointOn("tool")});
  cases.push_back({shipped("panda"), pointOn("panda_link8")});
  cases.push_back({shipped("planar_2r"), pointOn("tip", Eigen::Vector3d::Zero(), TaskSelection::fromRows({0, 1}))});
  cases.push_back({urStyle(), pointOn("tool0", Eigen::Vector3d(0, 0, 0.05))});
  for (const Case& c : cases) {
    const NumericSingularityModel ns(c.model, c.point);
    EXPECT_TRUE(ns.appliesTo(c.point));
    EXPECT_FALSE(ns.analytic());
    const Eigen::Index m = c.point.task.size(), n = c.model.nq();
    for (int trial = 0; trial < 25; ++trial) {
      Eigen::VectorXd q = rc.q(c.model);
      if (trial == 0) q.setConstant(0.02);  // near the stretched or folded arm for most robots
      TaskKinematics tk;
      computeTaskKinematics(c.model, stateAt(c.model, q), c.point, tk);
      EXPECT_LT((ns.jacobian(q) - tk.J).cwiseAbs().maxCoeff(), 1e-12) << c.model.name();
      const SingularityFactors f = ns.evaluate(q, 0.02);
      ASSERT_EQ(f.factors.size(), 1u);
      const SingularityFactor& s = f.factors[0];
      EXPECT_EQ(s.name, "sigma_min");
      EXPECT_EQ(s.eta, 0.02);
      const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(tk.J).singularValues();
      EXPECT_NEAR(std::abs(s.value), sigma(m - 1), 1e-12) << c.model.name();
      EXPECT_NEAR(s.value, f.u.dot(tk.J * f.v), 1e-12);
      if (m == n) {
        EXPECT_NEAR(f.constant * s.value, tk.J.determinant(), 1e-10 * std::max(1.0, f.constant)) << c.model.name();
      } else {
        EXPECT_EQ(f.constant, 0.0);
        EXPECT_GE(s.value, 0.0);  // no path: the unsigned value
      }
      if (sigma.size() > 1 && sigma(m - 2) - sigma(m - 1) < 1e-3) continue;  // a repeated value has no gradient
      const double h = 1e-6;
      for (Eigen::Index k = 0; k < n; ++k) {
        Eigen::VectorXd qp = q, qm = q;
        qp(k) += h;
        qm(k) -= h;
        const double fd = (ns.follow(qp, 0.02, f).factors[0].value - ns.follow(qm, 0.02, f).factors[0].value) / (2 * h);
        EXPECT_NEAR(s.gradient(k), fd, 1e-6 * std::max(1.0, std::abs(fd))) << c.model.name() << " q" << k << " trial " << trial;
      }
    }
  }
}

// The zeros of the UR-style arm's literature det J = s3 s5 a2 a3 (c2 a2 + c23 a3 + s234 d5).
TEST(NumericSingularities, UrStyleArmVanishesWhereItsLiteratureDeterminantDoes) {
  RandomConfigurations rc;
  const RobotModel ur = urStyle();
  EXPECT_EQ(findAnalyticSingularities(ur), nullptr);  // no closed form in opspace
  const NumericSingularityModel ns(ur, pointOn("tool0"));
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = rc.q(ur);
    for (int joint : {2, 4}) {  // elbow_joint, wrist_2_joint
      Eigen::VectorXd at = q, before = q, after = q;
      at(joint) = 0;
      before(joint) = -0.01;
      after(joint) = 0.01;
      EXPECT_LT(std::abs(ns.evaluate(at).factors[0].value), 1e-12) << "joint " << joint;
      const double sb = ns.evaluate(before).factors[0].value, sa = ns.evaluate(after).factors[0].value;
      EXPECT_LT(sb * sa, 0.0) << "joint " << joint << ": s changes sign across the singular set";
    }
  }
}

// Where closed forms exist, the numeric factor vanishes with each of them, and on the singular set
// its gradient is parallel to the closed form's (both are normal to the same surface).
TEST(NumericSingularities, CrossChecksTheShippedClosedForms) {
  RandomConfigurations rc;
  const RobotModel puma = shipped("puma560");
  const OperationalPoint tool = pointOn("link6", Eigen::Vector3d(0, 0, 0.1));
  const auto closed = findAnalyticSingularities(puma);
  ASSERT_NE(closed, nullptr);
  const auto all = findSingularities(puma, tool);
  EXPECT_EQ(all->factorNames(), (std::vector<std::string>{"elbow", "shoulder", "wrist", "sigma_min"}));
  EXPECT_FALSE(all->analytic());
  const NumericSingularityModel ns(puma, tool);
  auto parallel = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return std::abs(a.dot(b)) / (a.norm() * b.norm()); };
  for (int trial = 0; trial < 15; ++trial) {
    Eigen::VectorXd q = rc.q(puma);
    // The signs: det J = constant * product of the closed forms, so sign(s) = sign of that product.
    const SingularityFactors both = all->evaluate(q);
    double product = both.constant;
    for (const auto& f : both.factors)
      if (f.name != "sigma_min") product *= f.value;
    EXPECT_GT(product * both.factors.back().value, 0.0);
    // The wrist set q5 = 0 and the elbow set d4 c3 + a3 s3 = 0.
    Eigen::VectorXd wrist = q;
    wrist(4) = 0;
    const SingularityFactor w = ns.evaluate(wrist).factors[0];
    EXPECT_LT(std::abs(w.value), 1e-12);
    EXPECT_GT(parallel(w.gradient, closed->factor("wrist", wrist).gradient), 1 - 1e-9);
    Eigen::VectorXd elbow = q;
    elbow(2) = std::atan2(-0.4331, 0.0203) + M_PI;
    const SingularityFactor e = ns.evaluate(elbow).factors[0];
    EXPECT_LT(std::abs(e.value), 1e-12);
    EXPECT_GT(parallel(e.gradient, closed->factor("elbow", elbow).gradient), 1 - 1e-9);
  }
  // The Panda's wrist point (redundant by four): the followed factor changes sign where the
  // analytic elbow factor does, with parallel gradients there.
  const RobotModel panda = shipped("panda");
  const OperationalPoint wrist_point = pointOn("panda_link5", Eigen::Vector3d::Zero(), TaskSelection::position());
  const NumericSingularityModel np(panda, wrist_point);
  const auto elbow_form = findAnalyticSingularities(panda);
  Eigen::VectorXd q(7);
  q << 0.2, -0.6, 0.3, -0.9, 0.4, 1.8, 0.5;
  std::optional<SingularityFactors> last;
  double prev_numeric = 0, prev_closed = 0;
  int crossings = 0;
  for (int k = 0; k <= 200; ++k) {
    q(3) = -0.9 + 0.8 * k / 200.0;  // through q4* = -0.4670
    last = last ? np.follow(q, 0.01, *last) : np.evaluate(q, 0.01);
    const double s = last->factors[0].value, c = elbow_form->factor("elbow", q).value;
    if (k > 0 && (prev_closed > 0) != (c > 0)) {
      ++crossings;
      EXPECT_NE(prev_numeric > 0, s > 0) << "the numeric factor did not change sign with the closed form at q4 " << q(3);
    }
    prev_numeric = s, prev_closed = c;
  }
  EXPECT_EQ(crossings, 1);
  q(3) = -0.4670024236530116;
  const SingularityFactor at = np.evaluate(q).factors[0];
  EXPECT_LT(std::abs(at.value), 1e-9);
  EXPECT_GT(parallel(at.gradient, elbow_form->factor("elbow", q).gradient), 1 - 1e-6);
}

// The Panda's 6-D flange task: sigma_min >= 0 from q alone; followed along a path through the
// stretched-elbow singular pose it changes sign, linearly, and only once.
TEST(NumericSingularities, FollowingGivesARedundantTaskAContinuousSign) {
  const RobotModel panda = shipped("panda");
  const NumericSingularityModel ns(panda, pointOn("panda_link8"));
  Eigen::VectorXd q(7);
  q << 0.0, -0.785, 0.0, -0.767, 0.0, 1.571, 0.785;
  std::optional<SingularityFactors> followed;
  std::vector<double> s_followed, s_alone;
  for (int k = 0; k <= 60; ++k) {
    q(3) = -0.767 + 0.6 * k / 60.0;  // the singularity at q4 = -0.4670, k = 30
    followed = followed ? ns.follow(q, 0.01, *followed) : ns.evaluate(q, 0.01);
    s_followed.push_back(followed->factors[0].value);
    s_alone.push_back(ns.evaluate(q, 0.01).factors[0].value);  // no path: unsigned
  }
  int changes = 0, changes_alone = 0;
  for (size_t k = 1; k < s_followed.size(); ++k) {
    changes += (s_followed[k - 1] > 0) != (s_followed[k] > 0) && std::abs(s_followed[k]) > 1e-12 ? 1 : 0;
    changes_alone += (s_alone[k - 1] > 0) != (s_alone[k] > 0) && std::abs(s_alone[k]) > 1e-12 ? 1 : 0;
  }
  EXPECT_EQ(changes, 1);
  EXPECT_EQ(changes_alone, 0);
  EXPECT_GT(s_followed.front(), 0.03);
  EXPECT_LT(s_followed.back(), -0.03);
  // Linear through the crossing: the second difference is small against the first.
  for (size_t k = 27; k <= 33; ++k)
    EXPECT_LT(std::abs(s_followed[k + 1] - 2 * s_followed[k] + s_followed[k - 1]), 0.02 * std::abs(s_followed[k + 1] - s_followed[k - 1]))
        << k;
  // The latched pair: u^T J(q) v away from where it was taken, its gradient against central
  // differences, and its value against J from Simbody.
  q(3) = -0.6;
  const SingularityFactors here = ns.evaluate(q, 0.01);
  Eigen::VectorXd q1 = q;
  q1 << 0.1, -0.7, 0.05, -0.5, 0.08, 1.5, 0.7;  // near the crossing, off the pair's point
  const SingularityFactor l = ns.latched(q1, here.u, here.v, 0.01);
  TaskKinematics tk;
  computeTaskKinematics(panda, stateAt(panda, q1), pointOn("panda_link8"), tk);
  EXPECT_NEAR(l.value, here.u.dot(tk.J * here.v), 1e-12);
  EXPECT_GT(std::abs(l.value - ns.evaluate(q1).factors[0].value), 1e-4);  // not sigma_min there
  for (int k = 0; k < 7; ++k) {
    Eigen::VectorXd qp = q1, qm = q1;
    qp(k) += 1e-6;
    qm(k) -= 1e-6;
    const double fd = (ns.latched(qp, here.u, here.v, 0.01).value - ns.latched(qm, here.u, here.v, 0.01).value) / 2e-6;
    EXPECT_NEAR(l.gradient(k), fd, 1e-7) << k;
  }
  // A `previous` without this task's pair (another model's factors) is refused, not ignored.
  SingularityFactors foreign;
  EXPECT_THROW(ns.follow(q, 0.01, foreign), BadInput);
}

TEST(NumericSingularities, BadInputIsRefusedWithAMessage) {
  const RobotModel puma = shipped("puma560");
  const NumericSingularityModel ns(puma, pointOn("link6"));
  EXPECT_THROW(ns.evaluate(Eigen::VectorXd::Zero(5)), BadInput);
  EXPECT_THROW(ns.evaluate(Eigen::VectorXd::Constant(6, std::nan(""))), BadInput);
  EXPECT_THROW(ns.latched(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(5), Eigen::VectorXd::Zero(6), 0.1), BadInput);
  EXPECT_THROW(NumericSingularityModel(puma, pointOn("no_such_link")), BadInput);
  try {
    NumericSingularityModel(shipped("planar_2r"), pointOn("tip"));  // 6 rows, 2 coordinates
    ADD_FAILURE() << "a task with more rows than coordinates was accepted";
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("6 rows"), std::string::npos) << e.what();
  }
  const char* floating = R"(<robot name="f"><link name="world"/><link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
    <joint name="free" type="floating"><parent link="world"/><child link="b"/></joint></robot>)";
  const RobotModel flying = RobotModel::fromUrdfString(floating, "f.urdf");
  EXPECT_THROW(NumericSingularityModel(flying, pointOn("b")), Unsupported);
  EXPECT_THROW(findSingularities(flying, pointOn("b")), Unsupported);
  EXPECT_THROW(CombinedSingularityModel({std::make_shared<NumericSingularityModel>(puma, pointOn("link6")),
                                         std::make_shared<NumericSingularityModel>(puma, pointOn("link6"))}),
               BadInput);
  EXPECT_THROW(CombinedSingularityModel({}), BadInput);
  // The model does not apply to another task of the same robot.
  EXPECT_FALSE(ns.appliesTo(pointOn("link6", Eigen::Vector3d(0, 0, 0.1))));
  EXPECT_FALSE(ns.appliesTo(pointOn("link6", Eigen::Vector3d::Zero(), TaskSelection::position())));
}

}  // namespace
}  // namespace opspace::test
