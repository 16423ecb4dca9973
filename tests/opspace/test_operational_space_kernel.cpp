// The lean operational-space kernel (toolkit/opspace/operational_space_kernel, issue #10)
// against the Simbody route (computeOperationalSpaceModel), which shares no code with it
// below A, b, g and the task kinematics: every output on every shipped robot at seeded random
// states, at the configurations that hurt (zero, joint limits, near singular), with rotated
// task frames and every task selection; the property test on random generated chains
// (n = 2 ... 12); the articulated-body route to Lambda^-1 against the CRBA route; the two-rate
// split against the one-pass update; and the errors.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <random>
#include <thread>

#include <opspace/model/multi_arm.hpp>
#include <opspace/model/random_chain.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/dynamics/operational_space_kernel.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/matrix_compare.hpp"
#include "support/random_configurations.hpp"
#include "support/urdf_snippets.hpp"

namespace opspace::test {
namespace {

using Lambda6 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6>;

// Every output of the kernel against the Simbody route at one state. `cond` scales the
// tolerance of the quantities that pass through Lambda (their round-off grows with it).
template <int MaxDof>
void expectSameAsSimbody(const RobotModel& model, const OperationalPoint& point, const OperationalSpaceKernel& kernel,
                         const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, KernelWorkspace<MaxDof>& ws, const std::string& what) {
  SimTK::State s = model.defaultState();
  model.setState(s, q, qdot);
  OperationalSpaceModel ref;
  computeOperationalSpaceModel(model, s, point, {}, ref);
  kernel.update(q, qdot, ws);
  const double tol = 1e-11;
  EXPECT_TRUE(matricesNear(ws.A, ref.joint.A, tol, 1e-13)) << what << " A";
  EXPECT_TRUE(matricesNear(ws.b, ref.joint.b, tol, 1e-12)) << what << " b";
  EXPECT_TRUE(matricesNear(ws.g, ref.joint.g, tol, 1e-12)) << what << " g";
  EXPECT_TRUE(matricesNear(ws.p_BP, ref.task.p_BP, tol, 1e-13)) << what << " point";
  EXPECT_TRUE(matricesNear(ws.R_BL, ref.task.R_BL, tol, 1e-13)) << what << " R_BL";
  EXPECT_TRUE(matricesNear(ws.J_o, ref.task.J_o, tol, 1e-13)) << what << " J_o";
  EXPECT_TRUE(matricesNear(ws.J, ref.task.J, tol, 1e-13)) << what << " J";
  EXPECT_TRUE(matricesNear(ws.Jdot_qdot_o, ref.task.Jdot_qdot_o, tol, 1e-12)) << what << " Jdot qdot";
  EXPECT_TRUE(matricesNear(ws.Jdot_qdot, ref.task.Jdot_qdot, tol, 1e-12)) << what << " Jdot qdot (rows)";
  const double cond = ref.cond_Lambda_inv;
  EXPECT_TRUE(matricesNear(ws.Lambda_inv, ref.Lambda_inv, tol, 1e-13)) << what << " Lambda^-1";
  if (ref.singular) {
    // The kernel's pivot test may keep a state the eigen test drops, never the reverse for a
    // clearly rank-deficient Lambda^-1.
    if (ref.Lambda_inv_eigenvalues(0) <= 1e-13 * ref.Lambda_inv_eigenvalues(ref.Lambda_inv_eigenvalues.size() - 1)) {
      EXPECT_TRUE(ws.singular) << what << ": Lambda^-1 eigenvalues " << ref.Lambda_inv_eigenvalues.transpose();
    }
    return;
  }
  ASSERT_FALSE(ws.singular) << what << " (cond " << cond << ")";
  const double ltol = 1e-12 * std::max(1.0, cond);
  EXPECT_TRUE(matricesNear(ws.Lambda, *ref.Lambda, ltol)) << what << " Lambda (cond " << cond << ")";
  EXPECT_TRUE(matricesNear(ws.Jbar, *ref.Jbar, ltol)) << what << " Jbar";
  EXPECT_TRUE(matricesNear(ws.N_T, *ref.N_T, ltol, ltol)) << what << " N^T";
  EXPECT_TRUE(matricesNear(ws.mu, *ref.mu, ltol, ltol)) << what << " mu";
  EXPECT_TRUE(matricesNear(ws.p, *ref.p, ltol, ltol)) << what << " p";
  // An identity of the result on its own: J Jbar = I (eq. 21).
  const int m = kernel.taskSize();
  EXPECT_TRUE(matricesNear(ws.J * ws.Jbar, Eigen::MatrixXd::Identity(m, m), 0, ltol)) << what << " J Jbar";
}

OperationalPoint shippedPoint(const ShippedRobot& robot) {
  OperationalPoint P;
  P.link = robot.tip;
  P.p_L = robot.point + Eigen::Vector3d(0.03, -0.02, 0.05);
  P.task = TaskSelection::parse(robot.task);
  return P;
}

TEST(OperationalSpaceKernel, MatchesTheSimbodyRouteOnEveryShippedRobot) {
  RandomConfigurations rnd;
  int states = 0;
  for (const auto& robot : loadShippedRobots()) {
    const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
    for (const std::string& task : {robot.task, std::string("position")}) {
      OperationalPoint P = shippedPoint(robot);
      P.task = TaskSelection::parse(task);
      P.R_BT = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX())).toRotationMatrix();
      if (task != robot.task && robot.task != "full") continue;  // planar arms keep their plane
      if (robot.task != "full") P.R_BT.setIdentity();
      const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(model, P);
      ASSERT_EQ(kernel.dof(), model.nq());
      KernelWorkspace<kKernelSmallDof> ws;
      kernel.prepare(ws);
      for (int trial = 0; trial < 20; ++trial) {
        const Eigen::VectorXd q = rnd.q(model), qdot = rnd.qdot(model);
        expectSameAsSimbody(model, P, kernel, q, qdot, ws, robot.name + " " + task + " trial " + std::to_string(trial));
        ++states;
      }
      // The configurations that hurt: zero (stretched or folded for these arms), the lower
      // and upper joint limits, and limits mixed.
      const Eigen::VectorXd lo = model.lowerLimits().cwiseMax(-M_PI), hi = model.upperLimits().cwiseMin(M_PI);
      Eigen::VectorXd mixed = lo;
      for (int i = 1; i < model.nq(); i += 2) mixed(i) = hi(i);
      for (const Eigen::VectorXd& q : {Eigen::VectorXd(Eigen::VectorXd::Zero(model.nq())), Eigen::VectorXd(lo), Eigen::VectorXd(hi), mixed}) {
        expectSameAsSimbody(model, P, kernel, q, rnd.qdot(model), ws, robot.name + " " + task + " at a limit or zero");
        ++states;
      }
    }
  }
  EXPECT_GE(states, 5 * 24);
}

// Approaching the stretched singularity of the planar 2R arm (q2 -> 0): the kernel follows
// the Simbody route while Lambda^-1 stays regular, and flags the singular state itself.
TEST(OperationalSpaceKernel, FollowsTheSimbodyRouteIntoTheStretchedSingularity) {
  const ShippedRobot robot = findShippedRobot("planar_2r");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  OperationalPoint P = shippedPoint(robot);
  P.p_L = robot.point;  // on the line of the links: singular at q2 = 0
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(model, P);
  KernelWorkspace<kKernelSmallDof> ws;
  kernel.prepare(ws);
  for (double q2 : {0.3, 1e-2, 1e-3, 1e-4}) {
    expectSameAsSimbody(model, P, kernel, Eigen::Vector2d(0.7, q2), Eigen::Vector2d(0.4, -0.9), ws, "q2 = " + std::to_string(q2));
    EXPECT_FALSE(ws.singular) << q2;
  }
  kernel.update(Eigen::Vector2d(0.7, 0.0), Eigen::Vector2d(0.4, -0.9), ws);
  EXPECT_TRUE(ws.singular);
}

// The property test of issue #10: random chains with n = 2 ... 12 (revolute, continuous and
// prismatic joints, random axes, frames and inertias, fixed links folded in), every output
// against the Simbody route, with both workspace bounds where they apply.
TEST(OperationalSpaceKernel, MatchesTheSimbodyRouteOnRandomChains) {
  RandomConfigurations rnd;
  std::mt19937 chain_rng(rnd.seed() + 1);
  int compared = 0;
  for (int n = 2; n <= 12; ++n)
    for (int chain = 0; chain < 3; ++chain) {
      const RobotModel model = RobotModel::fromUrdfString(randomChainUrdf(n, chain_rng), "chain n=" + std::to_string(n));
      OperationalPoint P;
      P.link = "tip";
      P.p_L = Eigen::Vector3d(0.05, 0.01, -0.02);
      P.task = chain == 2 ? TaskSelection::position() : TaskSelection::full();
      if (n < 6 && chain != 2) P.task = TaskSelection::fromRows({0, 1});  // keep Lambda^-1 regular
      const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(model, P);
      KernelWorkspace<kKernelLargeDof> large;
      kernel.prepare(large);
      KernelWorkspace<kKernelSmallDof> small;
      if (n <= kKernelSmallDof) kernel.prepare(small);
      for (int trial = 0; trial < 5; ++trial) {
        const Eigen::VectorXd q = rnd.q(model), qdot = rnd.qdot(model);
        const std::string what = "n = " + std::to_string(n) + " chain " + std::to_string(chain) + " trial " + std::to_string(trial);
        expectSameAsSimbody(model, P, kernel, q, qdot, large, what);
        if (n <= kKernelSmallDof) expectSameAsSimbody(model, P, kernel, q, qdot, small, what + " (MaxDof 8)");
        ++compared;
      }
    }
  EXPECT_EQ(compared, 11 * 3 * 5);
}

// Any size (#21): chains beyond the old 16-joint bound, up to the 64-joint workspace, and
// branched trees (a torso with arms, a hand with fingers), every output against the Simbody
// route, with the workspace sized once.
TEST(OperationalSpaceKernel, MatchesTheSimbodyRouteOnLongChainsAndTrees) {
  RandomConfigurations rnd;
  std::mt19937 chain_rng(rnd.seed() + 2);
  auto ws = std::make_unique<KernelWorkspace<kKernelMaxDof>>();
  int compared = 0;
  for (const double branch : {0.0, 0.4})
    for (int n : {17, 24, 48, 64}) {
      RandomChainOptions o;
      o.branch_chance = branch;
      const std::string label = std::string(branch > 0 ? "tree" : "chain") + " n=" + std::to_string(n);
      const RobotModel model = RobotModel::fromUrdfString(randomChainUrdf(n, chain_rng, o), label);
      ASSERT_EQ(model.nq(), n) << label;
      for (const char* link : branch > 0 ? std::vector<const char*>{"tip", "tip_b"} : std::vector<const char*>{"tip"}) {
        OperationalPoint P;
        P.link = link;
        P.p_L = Eigen::Vector3d(0.05, 0.01, -0.02);
        P.task = TaskSelection::full();
        const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(model, P);
        kernel.prepare(*ws);
        for (int trial = 0; trial < 2; ++trial) {
          expectSameAsSimbody(model, P, kernel, rnd.q(model), rnd.qdot(model), *ws, label + " " + link + " trial " + std::to_string(trial));
          ++compared;
        }
      }
    }
  EXPECT_EQ(compared, 4 * 2 + 4 * 2 * 2);
  // A workspace too small names the joint count.
  std::mt19937 rng(9);
  const RobotModel twenty = RobotModel::fromUrdfString(randomChainUrdf(20, rng), "twenty");
  OperationalPoint tip;
  tip.link = "tip";
  KernelWorkspace<kKernelLargeDof> large;
  try {
    OperationalSpaceKernel::compile(twenty, tip).prepare(large);
    ADD_FAILURE() << "a 20-joint chain fitted a MaxDof 16 workspace";
  } catch (const Unsupported& e) {
    EXPECT_NE(std::string(e.what()).find("20 joints"), std::string::npos) << e.what();
  }
}

// Lambda^-1 by the articulated-body recursion (no A, no A^-1) equals J A^-1 J^T from CRBA and
// Cholesky, on the shipped robots and random chains.
TEST(OperationalSpaceKernel, ArticulatedBodyRouteToLambdaInverseMatchesCrba) {
  RandomConfigurations rnd;
  std::mt19937 chain_rng(rnd.seed() + 2);
  std::vector<std::pair<RobotModel, OperationalPoint>> cases;
  for (const auto& robot : loadShippedRobots()) cases.emplace_back(RobotModel::fromUrdfFile(robot.urdf_path), shippedPoint(robot));
  for (int n : {3, 7, 12}) {
    OperationalPoint P;
    P.link = "tip";
    P.p_L = Eigen::Vector3d(0.02, 0.03, 0.01);
    cases.emplace_back(RobotModel::fromUrdfString(randomChainUrdf(n, chain_rng), "chain"), P);
  }
  for (const auto& [model, P] : cases) {
    const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(model, P);
    KernelWorkspace<kKernelLargeDof> ws;
    kernel.prepare(ws);
    Lambda6 recursive;
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = rnd.q(model);
      kernel.update(q, Eigen::VectorXd::Zero(model.nv()), ws);
      const Eigen::MatrixXd crba = ws.Lambda_inv;
      kernel.inverseInertiaRecursive(q, ws, recursive);
      EXPECT_TRUE(matricesNear(recursive, crba, 1e-11, 1e-13)) << model.name() << " n = " << model.nq();
      ws.Lambda_inv.setZero();
      kernel.lambdaInverse(q, ws);
      EXPECT_TRUE(matricesNear(ws.Lambda_inv, crba, 1e-14, 1e-15)) << model.name() << " (Lambda^-1 alone)";
    }
  }
}

// The two-rate split: coefficients from the slow layer at q, servo at (q, qdot), equal to the
// torque of the one-pass update at the same state, Gamma = J^T (Lambda F* + mu + p) + N^T Gamma_0.
TEST(OperationalSpaceKernel, ServoWithCachedCoefficientsEqualsTheOnePassTorque) {
  RandomConfigurations rnd;
  std::mt19937 chain_rng(rnd.seed() + 3);
  std::vector<std::pair<RobotModel, OperationalPoint>> cases;
  const ShippedRobot panda = findShippedRobot("panda");
  cases.emplace_back(RobotModel::fromUrdfFile(panda.urdf_path), shippedPoint(panda));
  for (int n : {4, 8}) {
    OperationalPoint P;
    P.link = "tip";
    P.task = TaskSelection::position();
    cases.emplace_back(RobotModel::fromUrdfString(randomChainUrdf(n, chain_rng), "chain"), P);
  }
  for (const auto& [model, P] : cases) {
    const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(model, P);
    KernelWorkspace<kKernelSmallDof> ws;
    kernel.prepare(ws);
    ServoCoefficients<kKernelSmallDof> c;
    ServoIO<kKernelSmallDof> io;
    kernel.prepare(io);
    const int m = kernel.taskSize();
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = rnd.q(model), qdot = rnd.qdot(model, 2.0);
      kernel.updateCoefficients(q, ws, c);
      ASSERT_FALSE(c.singular);
      for (int r = 0; r < m; ++r) {
        io.x_error(r) = rnd.uniform(-0.1, 0.1);
        io.xdot_d(r) = rnd.uniform(-1, 1);
        io.xddot_d(r) = rnd.uniform(-5, 5);
      }
      for (int i = 0; i < model.nq(); ++i) io.Gamma_0(i) = rnd.uniform(-3, 3);
      servo(c, qdot, io);
      kernel.update(q, qdot, ws);
      const Eigen::VectorXd Fstar = io.xddot_d - io.kv * (ws.J * qdot - io.xdot_d) - io.kp * io.x_error;
      const Eigen::VectorXd expected = ws.J.transpose() * (ws.Lambda * Fstar + ws.mu + ws.p) + ws.N_T * io.Gamma_0;
      EXPECT_TRUE(matricesNear(io.Gamma, expected, 1e-11, 1e-11)) << model.name() << " trial " << trial;
      // The cached velocity coefficients reproduce mu at any other speed too.
      const Eigen::VectorXd other = rnd.qdot(model, 3.0);
      kernel.update(q, other, ws);
      Eigen::VectorXd qq(model.nq() * (model.nq() + 1) / 2);
      for (int j = 0, k = 0; j < model.nq(); ++j)
        for (int i = 0; i <= j; ++i) qq(k++) = other(i) * other(j);
      EXPECT_TRUE(matricesNear(c.Pi * qq, ws.mu, 1e-11, 1e-11)) << model.name();
    }
  }
}

// One kernel, one workspace per thread: the threads' results equal the single-thread ones.
TEST(OperationalSpaceKernel, IsSharedByThreadsWithOneWorkspaceEach) {
  const ShippedRobot robot = findShippedRobot("panda");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(model, shippedPoint(robot));
  RandomConfigurations rnd;
  std::vector<Eigen::VectorXd> qs, qdots;
  for (int i = 0; i < 200; ++i) qs.push_back(rnd.q(model)), qdots.push_back(rnd.qdot(model));
  auto run = [&](std::vector<Eigen::MatrixXd>& out) {
    KernelWorkspace<kKernelSmallDof> ws;
    kernel.prepare(ws);
    for (size_t i = 0; i < qs.size(); ++i) {
      kernel.update(qs[i], qdots[i], ws);
      Eigen::MatrixXd result(ws.N_T.rows(), ws.N_T.cols() + ws.Jbar.cols() + 1);
      result << ws.N_T, ws.Jbar, ws.b;
      out.push_back(result);
    }
  };
  std::vector<Eigen::MatrixXd> serial, a, b;
  run(serial);
  std::thread t1([&] { run(a); }), t2([&] { run(b); });
  t1.join();
  t2.join();
  ASSERT_EQ(a.size(), serial.size());
  for (size_t i = 0; i < serial.size(); ++i) {
    EXPECT_EQ(a[i], serial[i]) << i;
    EXPECT_EQ(b[i], serial[i]) << i;
  }
}

// The report through the kernel (computeOperationalSpaceModel(kernel, ...)) applies the same
// eigen-based policies as the Simbody route, also at a singular state.
TEST(OperationalSpaceKernel, ReportAppliesTheSimbodyRoutesPolicies) {
  const ShippedRobot robot = findShippedRobot("planar_2r");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  OperationalPoint P = shippedPoint(robot);
  P.p_L = robot.point;  // singular at q2 = 0
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(model, P);
  KernelWorkspace<kKernelSmallDof> ws;
  kernel.prepare(ws);
  for (const RegularizedInverse policy : {RegularizedInverse::exact(), RegularizedInverse::truncate(), RegularizedInverse::damp(1e-3)})
    for (double q2 : {0.5, 0.0}) {
      OperationalSpaceOptions options;
      options.inverse = policy;
      const Eigen::Vector2d q(0.3, q2), qdot(1.0, -0.5);
      SimTK::State s = model.defaultState();
      model.setState(s, q, qdot);
      OperationalSpaceModel ref, out;
      computeOperationalSpaceModel(model, s, P, options, ref);
      computeOperationalSpaceModel(kernel, q, qdot, options, ws, out);
      const std::string what = policy.describe() + " q2 = " + std::to_string(q2);
      EXPECT_EQ(out.singular, ref.singular) << what;
      EXPECT_EQ(out.rank, ref.rank) << what;
      ASSERT_EQ(out.Lambda.has_value(), ref.Lambda.has_value()) << what;
      if (ref.Lambda) {
        EXPECT_TRUE(matricesNear(*out.Lambda, *ref.Lambda, 1e-10, 1e-12)) << what;
        EXPECT_TRUE(matricesNear(*out.mu, *ref.mu, 1e-10, 1e-10)) << what;
        EXPECT_TRUE(matricesNear(*out.N_T, *ref.N_T, 1e-10, 1e-12)) << what;
      }
    }
}

TEST(OperationalSpaceKernel, RefusesWhatItDoesNotModel) {
  const ShippedRobot robot = findShippedRobot("panda");
  const RobotModel panda = RobotModel::fromUrdfFile(robot.urdf_path);
  OperationalPoint P = shippedPoint(robot);
  P.link = "no_such_link";
  EXPECT_THROW(OperationalSpaceKernel::compile(panda, P), std::invalid_argument);
  // A chain longer than the workspace bound.
  std::mt19937 rng(7);
  const RobotModel twelve = RobotModel::fromUrdfString(randomChainUrdf(12, rng), "twelve");
  OperationalPoint tip;
  tip.link = "tip";
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(twelve, tip);
  KernelWorkspace<kKernelSmallDof> small;
  try {
    kernel.prepare(small);
    ADD_FAILURE() << "a 12-joint chain fitted a MaxDof 8 workspace";
  } catch (const Unsupported& e) {
    EXPECT_NE(std::string(e.what()).find("12 joints"), std::string::npos) << e.what();
  }
  // Mimic joints.
  const std::string mimic = robotXml(linkXml("base", "") + linkXml("a") + linkXml("b") +
                                     jointXml("j1", "revolute", "base", "a") +
                                     jointXml("j2", "revolute", "a", "b", "0.3 0 0", "0 0 0", "0 0 1", "<mimic joint=\"j1\"/>"));
  const RobotModel mimic_model = RobotModel::fromUrdfString(mimic, "mimic");
  OperationalPoint b;
  b.link = "b";
  b.task = TaskSelection::position();
  try {
    OperationalSpaceKernel::compile(mimic_model, b);
    ADD_FAILURE() << "a mimic joint was compiled";
  } catch (const Unsupported& e) {
    EXPECT_NE(std::string(e.what()).find("mimic"), std::string::npos) << e.what();
  }
  // A closed chain: two arms holding one object (loop welds are Simbody constraints).
  const ShippedMultiArm pair = findShippedMultiArm("two_planar_3r");
  const MultiArmSystem sys = composeMultiArm(pair.spec);
  const RobotModel closed = RobotModel::fromUrdfString(sys.urdf_xml, pair.name, sys.options);
  OperationalPoint object;
  object.link = sys.object_link;
  try {
    OperationalSpaceKernel::compile(closed, object);
    ADD_FAILURE() << "a closed chain was compiled";
  } catch (const Unsupported& e) {
    EXPECT_NE(std::string(e.what()).find("constraints"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace opspace::test
