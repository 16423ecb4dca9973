// The public Model/Data API (<opspace/compute.hpp>) against the Simbody route, which shares no
// code with the kernel below A, b, g and the task kinematics:
//   * every shipped robot, seeded random states plus the limits: the kernel route's report
//     (built from the kernel's own factors) equals Simbody's, and the identities of §3 hold;
//   * several operational points in one pass (the joint-space pass once, updateFrom for the
//     others) equal one single-point computation each;
//   * the report without a second factorisation equals the old report that refactored A and
//     Lambda^-1 (completeOperationalSpaceModel), and a wrong Jbar (J+) is caught by J A^-1 N^T;
//   * the fallbacks (closed chain, mimic joints) are recorded, never silent;
//   * one Model shared by threads, one Data each;
//   * bad input: sizes, NaN, a Data of another model, unknown links, empty point lists.
#include <Simbody.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <thread>

#include <opspace/compute.hpp>
#include <opspace/dynamics/operational_space_kernel.hpp>
#include <opspace/model/multi_arm.hpp>
#include <opspace/model/random_chain.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/shipped_models.hpp>
#include <opspace/systems/shipped_robots.hpp>

#include "support/matrix_compare.hpp"
#include "support/random_configurations.hpp"
#include "support/urdf_snippets.hpp"

namespace opspace::test {
namespace {


// Simbody's route at (q, qdot) for one point: the reference.
OperationalSpaceModel simbodyReference(const RobotModel& robot, const OperationalPoint& point, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& qdot) {
  SimTK::State s = robot.defaultState();
  robot.setState(s, q, qdot);
  OperationalSpaceModel ref;
  computeOperationalSpaceModel(robot, s, point, {}, ref);
  return ref;
}

void expectSameReport(const OperationalSpaceModel& a, const OperationalSpaceModel& ref, const std::string& what) {
  const double tol = 1e-11;
  EXPECT_TRUE(matricesNear(a.joint.A, ref.joint.A, tol, 1e-13)) << what << " A";
  EXPECT_TRUE(matricesNear(a.joint.b, ref.joint.b, tol, 1e-12)) << what << " b";
  EXPECT_TRUE(matricesNear(a.joint.g, ref.joint.g, tol, 1e-12)) << what << " g";
  EXPECT_TRUE(matricesNear(a.task.J, ref.task.J, tol, 1e-13)) << what << " J";
  EXPECT_TRUE(matricesNear(a.task.Jdot_qdot, ref.task.Jdot_qdot, tol, 1e-12)) << what << " Jdot qdot";
  EXPECT_TRUE(matricesNear(a.Lambda_inv, ref.Lambda_inv, tol, 1e-13)) << what << " Lambda^-1";
  EXPECT_TRUE(matricesNear(a.Lambda_inv_eigenvalues, ref.Lambda_inv_eigenvalues, tol, 1e-13)) << what << " eig";
  EXPECT_EQ(a.singular, ref.singular) << what;
  EXPECT_EQ(a.rank, ref.rank) << what;
  // det(J J^T): the kernel's report takes it from a fixed-size Cholesky, the Simbody route
  // from Eigen's LU of the dynamic product.
  EXPECT_NEAR(a.det_JJT, ref.det_JJT, 1e-12 * std::max(1.0, std::abs(ref.det_JJT))) << what << " det(J J^T)";
  if (ref.singular) return;
  const double t = roundoff(static_cast<int>(a.joint.A.rows()), ref.cond_Lambda_inv) + 1e-11;
  ASSERT_TRUE(a.Lambda && a.Jbar && a.N_T && a.mu && a.p && a.Lambda_eigenvalues) << what;
  EXPECT_TRUE(matricesNear(*a.Lambda, *ref.Lambda, t)) << what << " Lambda";
  EXPECT_TRUE(matricesNear(*a.Lambda_eigenvalues, *ref.Lambda_eigenvalues, t)) << what << " eig(Lambda)";
  EXPECT_TRUE(matricesNear(*a.Jbar, *ref.Jbar, t)) << what << " Jbar";
  EXPECT_TRUE(matricesNear(*a.N_T, *ref.N_T, t, t)) << what << " N^T";
  EXPECT_TRUE(matricesNear(*a.mu, *ref.mu, t, 1e-10)) << what << " mu";
  EXPECT_TRUE(matricesNear(*a.p, *ref.p, t, 1e-10)) << what << " p";
  EXPECT_NEAR(a.cond_Lambda_inv, ref.cond_Lambda_inv, t * ref.cond_Lambda_inv) << what;
}

// The identities of §3 that a wrong generalized inverse breaks: J Jbar = I (any right inverse
// passes this one), J A^-1 N^T = 0 (dynamic consistency, eq. 26: only Jbar passes) and N^T N^T = N^T.
::testing::AssertionResult identitiesHold(const OperationalSpaceModel& r) {
  const Eigen::MatrixXd& J = r.task.J;
  const int m = static_cast<int>(J.rows()), n = static_cast<int>(J.cols());
  const Eigen::MatrixXd Ainv = r.joint.A.llt().solve(Eigen::MatrixXd::Identity(n, n));
  const double tol = roundoff(n, r.cond_Lambda_inv) * 10;
  const double e1 = (J * *r.Jbar - Eigen::MatrixXd::Identity(m, m)).cwiseAbs().maxCoeff();
  const double e2 = (J * Ainv * *r.N_T).cwiseAbs().maxCoeff() / std::max(1.0, (J * Ainv).cwiseAbs().maxCoeff());
  const double e3 = (*r.N_T * *r.N_T - *r.N_T).cwiseAbs().maxCoeff();
  if (e1 <= tol && e2 <= tol && e3 <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "J Jbar - I " << e1 << ", J A^-1 N^T " << e2 << ", N^T N^T - N^T " << e3
                                       << " (tolerance " << tol << ")";
}

TEST(ModelApi, KernelRouteEqualsSimbodyOnEveryShippedRobot) {
  RandomConfigurations rc;
  for (const ShippedRobot& r : loadShippedRobots()) {
    const Model model = shippedModel(r.name);
    ASSERT_EQ(model.route(), ModelRoute::Kernel) << r.name << ": " << model.fallbackReason();
    Data data(model);
    for (const Eigen::VectorXd& q : rc.sweep(model.robot(), 10)) {
      const Eigen::VectorXd qdot = rc.qdot(model.robot(), 1.5);
      compute(model, data, q, qdot);
      const OperationalSpaceModel ref = simbodyReference(model.robot(), model.point(0), q, qdot);
      expectSameReport(data.result(0), ref, r.name);
      if (!ref.singular) {
        EXPECT_TRUE(identitiesHold(data.result(0))) << r.name;
      }
    }
  }
}

TEST(ModelApi, SimbodyRouteIsTheReferenceItself) {
  const Model model = shippedModel("puma560", ModelRoute::Simbody);
  EXPECT_EQ(model.route(), ModelRoute::Simbody);
  EXPECT_EQ(model.describeRoute(), "simbody");
  EXPECT_THROW(model.kernel(0), Unsupported);
  Data data(model);
  RandomConfigurations rc;
  const Eigen::VectorXd q = rc.q(model.robot()), qdot = rc.qdot(model.robot());
  compute(model, data, q, qdot);
  const OperationalSpaceModel ref = simbodyReference(model.robot(), model.point(0), q, qdot);
  EXPECT_TRUE(matricesNear(*data.result().Lambda, *ref.Lambda, 0.0)) << "the same code path, bit for bit";
  // The state overload reads a simulation's state directly.
  SimTK::State s = model.robot().defaultState();
  model.robot().setState(s, q, qdot);
  const Model kernel_model = model.withRoute(ModelRoute::Kernel);
  Data kd(kernel_model);
  compute(kernel_model, kd, s);
  expectSameReport(kd.result(), ref, "state overload");
}

TEST(ModelApi, SeveralPointsInOnePassEqualOnePointEach) {
  const ShippedRobot r = findShippedRobot("panda");
  OperationalPoint flange = {"panda_link8", Eigen::Vector3d(0, 0, 0.1), Eigen::Matrix3d::Identity(), TaskSelection::full()};
  OperationalPoint elbow = {"panda_link4", Eigen::Vector3d(0.05, 0, 0), Eigen::Matrix3d::Identity(), TaskSelection::position()};
  OperationalPoint wrist = {"panda_link6", Eigen::Vector3d::Zero(),
                            Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
                            TaskSelection::parse("vx,vz,wy")};
  const Model model = Model::fromUrdfFile(r.urdf_path, {flange, elbow, wrist});
  ASSERT_EQ(model.route(), ModelRoute::Kernel);
  ASSERT_EQ(model.pointCount(), 3);
  Data data(model);
  RandomConfigurations rc;
  for (const Eigen::VectorXd& q : rc.sweep(model.robot(), 8)) {
    const Eigen::VectorXd qdot = rc.qdot(model.robot(), 2.0);
    compute(model, data, q, qdot);
    for (int i = 0; i < 3; ++i) {
      const OperationalSpaceModel ref = simbodyReference(model.robot(), model.point(i), q, qdot);
      expectSameReport(data.result(i), ref, "point " + std::to_string(i));
      // And against a one-point model of the kernel: the shared pass changes nothing.
      const Model single = model.withPoints({model.point(i)});
      Data sd(single);
      compute(single, sd, q, qdot);
      EXPECT_TRUE(matricesNear(data.result(i).Lambda_inv, sd.result().Lambda_inv, 1e-14)) << "point " << i;
      if (sd.result().Jbar) {
        EXPECT_TRUE(matricesNear(*data.result(i).Jbar, *sd.result().Jbar, 1e-13)) << "point " << i;
      }
    }
  }
}

TEST(ModelApi, ReportUsesTheKernelsFactorsAndCatchesAWrongInverse) {
  const Model model = shippedModel("panda");
  Data data(model);
  RandomConfigurations rc;
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = rc.q(model.robot()), qdot = rc.qdot(model.robot());
    compute(model, data, q, qdot);
    const OperationalSpaceModel& r = data.result();
    if (r.singular) continue;
    // The old report: A and Lambda^-1 factored again by Eigen (the route before this change).
    OperationalSpaceModel old;
    old.joint = r.joint;
    old.task = r.task;
    completeOperationalSpaceModel(model.name(), {}, old);
    expectSameReport(r, old, "refactored");
    EXPECT_TRUE(identitiesHold(r));
    // Mutation: the pseudo-inverse J+ in place of Jbar (a classic wrong implementation). It is
    // a right inverse (J J+ = I) but not dynamically consistent: J A^-1 N^T != 0.
    const Eigen::MatrixXd& J = r.task.J;
    const Eigen::MatrixXd Jplus = J.transpose() * (J * J.transpose()).inverse();
    OperationalSpaceModel wrong = r;
    wrong.Jbar = Jplus;
    wrong.N_T = Eigen::MatrixXd::Identity(J.cols(), J.cols()) - J.transpose() * Jplus.transpose();
    EXPECT_FALSE(identitiesHold(wrong)) << "J+ passed for Jbar at sample " << k;
    // Mutation: Lambda^-1 taken from a model with the last link 1 % heavier.
    OperationalSpaceModel heavy = r;
    heavy.Lambda_inv *= 1.01;
    EXPECT_FALSE(matricesNear(heavy.Lambda_inv, r.Lambda_inv, 1e-11)) << "a 1 % error passed the comparison";
  }
}

TEST(ModelApi, FallbacksAreRecorded) {
  // A closed chain: two planar arms holding one object (loop welds are Simbody constraints).
  const ShippedMultiArm pair = findShippedMultiArm("two_planar_3r");
  const MultiArmSystem sys = composeMultiArm(pair.spec);
  OperationalPoint object;
  object.link = sys.object_link;
  object.task = TaskSelection::planar();
  const Model closed = Model::fromUrdfString(sys.urdf_xml, pair.name, {object}, sys.options);
  EXPECT_EQ(closed.requestedRoute(), ModelRoute::Kernel);
  EXPECT_EQ(closed.route(), ModelRoute::Simbody);
  EXPECT_NE(closed.fallbackReason().find("constraints"), std::string::npos) << closed.fallbackReason();
  EXPECT_NE(closed.describeRoute().find("simbody ("), std::string::npos);
  // Mimic joints.
  const std::string mimic = robotXml(linkXml("base", "") + linkXml("a") + linkXml("b") +
                                     jointXml("j1", "revolute", "base", "a") +
                                     jointXml("j2", "revolute", "a", "b", "0.3 0 0", "0 0 0", "0 0 1", "<mimic joint=\"j1\"/>"));
  OperationalPoint b;
  b.link = "b";
  b.task = TaskSelection::position();
  const Model m = Model::fromUrdfString(mimic, "mimic", {b});
  EXPECT_EQ(m.route(), ModelRoute::Simbody);
  EXPECT_NE(m.fallbackReason().find("mimic"), std::string::npos) << m.fallbackReason();
  Data d(m);
  compute(m, d, Eigen::VectorXd::Constant(1, 0.4), Eigen::VectorXd::Zero(1));
  EXPECT_EQ(d.result().Lambda_inv.rows(), 3);
}

// Any size (#21): a tree of 24 and of 48 joints with two operational points on different
// branches runs on the kernel, both points in one pass, and equals the Simbody route point by
// point; 65 joints is beyond the kernel's bound, and that fallback is recorded with the count.
TEST(ModelApi, LargeTreesRunOnTheKernelWithSeveralPointsAndBeyondTheBoundFallBackSaying) {
  RandomConfigurations rnd;
  std::mt19937 rng(rnd.seed() + 5);
  RandomChainOptions o;
  o.branch_chance = 0.4;
  for (int n : {24, 48}) {
    const auto robot = std::make_shared<const RobotModel>(RobotModel::fromUrdfString(randomChainUrdf(n, rng, o), "tree" + std::to_string(n)));
    OperationalPoint a, b;
    a.link = "tip";
    b.link = "tip_b";
    b.task = TaskSelection::position();
    const Model model = Model::referencing(*robot, {a, b});
    ASSERT_EQ(model.route(), ModelRoute::Kernel) << model.fallbackReason();
    Data data(model);
    for (int trial = 0; trial < 2; ++trial) {
      const Eigen::VectorXd q = rnd.q(*robot), qdot = rnd.qdot(*robot);
      compute(model, data, q, qdot);
      expectSameReport(data.result(0), simbodyReference(*robot, a, q, qdot), "n = " + std::to_string(n) + " tip");
      expectSameReport(data.result(1), simbodyReference(*robot, b, q, qdot), "n = " + std::to_string(n) + " tip_b");
    }
  }
  std::mt19937 rng65(65);
  OperationalPoint tip;
  tip.link = "tip";
  const Model big = Model::fromUrdfString(randomChainUrdf(65, rng65), "chain65", {tip});
  EXPECT_EQ(big.route(), ModelRoute::Simbody);
  EXPECT_NE(big.fallbackReason().find("65 joints"), std::string::npos) << big.fallbackReason();
  EXPECT_NE(big.describeRoute().find("65 joints"), std::string::npos) << big.describeRoute();
}

// shippedModel(name): a robot, a macro/mini system and a multi-arm closed chain by name, each
// with its registry's point. The composed macro/mini runs on the kernel and equals Simbody; the
// closed chain falls back to Simbody and says why; an unknown name lists the shipped ones.
TEST(ModelApi, ShippedModelsByName) {
  const ShippedRobot panda = findShippedRobot("panda");
  const Model robot = shippedModel("panda");
  EXPECT_EQ(robot.point(0).link, panda.tip);
  EXPECT_EQ(robot.robot().nq(), 7);

  const ShippedMacroMini shipped = findShippedMacroMini("spatial_3r_on_puma");
  const Model mm = shippedModel(shipped.name);
  ASSERT_EQ(mm.route(), ModelRoute::Kernel) << mm.fallbackReason();
  EXPECT_EQ(mm.point(0).link, shipped.operationalPoint().link);
  EXPECT_EQ(mm.robot().nq(), shipped.nominal_q.size());
  Data data(mm);
  RandomConfigurations rc;
  for (const Eigen::VectorXd& q : rc.sweep(mm.robot(), 5)) {
    const Eigen::VectorXd qdot = rc.qdot(mm.robot(), 1.0);
    compute(mm, data, q, qdot);
    expectSameReport(data.result(0), simbodyReference(mm.robot(), mm.point(0), q, qdot), shipped.name);
  }

  const Model pair = shippedModel("two_planar_3r");
  EXPECT_EQ(pair.route(), ModelRoute::Simbody);
  EXPECT_NE(pair.fallbackReason().find("constraints"), std::string::npos) << pair.fallbackReason();
  EXPECT_EQ(pair.point(0).link, "object");

  try {
    shippedModel("pumaa560");
    ADD_FAILURE() << "an unknown name was accepted";
  } catch (const BadInput& e) {
    for (const char* n : {"puma560", "spatial_3r_on_puma", "two_panda"})
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}

TEST(ModelApi, OneModelSharedByThreads) {
  const Model model = shippedModel("panda");
  RandomConfigurations rc;
  std::vector<Eigen::VectorXd> qs, qds;
  for (int k = 0; k < 200; ++k) qs.push_back(rc.q(model.robot())), qds.push_back(rc.qdot(model.robot()));
  std::vector<Eigen::MatrixXd> sequential(qs.size()), parallel(qs.size());
  Data d(model);
  for (size_t k = 0; k < qs.size(); ++k) {
    compute(model, d, qs[k], qds[k]);
    sequential[k] = d.result().Lambda_inv;
  }
  auto work = [&](size_t begin) {
    Data mine(model);
    for (size_t k = begin; k < qs.size(); k += 2) {
      compute(model, mine, qs[k], qds[k]);
      parallel[k] = mine.result().Lambda_inv;
    }
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  for (size_t k = 0; k < qs.size(); ++k) EXPECT_TRUE(matricesNear(parallel[k], sequential[k], 0.0)) << k;
}

template <class F>
std::string badInputMessage(F f) {
  try {
    f();
  } catch (const BadInput& e) {
    return e.what();
  }
  return "(no BadInput thrown)";
}

TEST(ModelApi, BadInputIsRefusedWithAClearMessage) {
  const Model model = shippedModel("panda");
  Data data(model);
  const Eigen::VectorXd q7 = Eigen::VectorXd::Zero(7);
  EXPECT_NE(badInputMessage([&] { compute(model, data, Eigen::VectorXd::Zero(6), q7); }).find("q has 6 entries"),
            std::string::npos);
  EXPECT_NE(badInputMessage([&] { compute(model, data, q7, Eigen::VectorXd::Zero(8)); }).find("qdot has 8 entries"),
            std::string::npos);
  Eigen::VectorXd nan = q7;
  nan(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(badInputMessage([&] { compute(model, data, nan, q7); }).find("q[3] is not finite"), std::string::npos);
  EXPECT_NE(badInputMessage([&] { data.result(); }).find("no result yet"), std::string::npos);
  const Model other = shippedModel("puma560");
  EXPECT_NE(badInputMessage([&] { compute(other, data, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)); })
                .find("made for model 'panda'"),
            std::string::npos);
  const ShippedRobot r = findShippedRobot("panda");
  OperationalPoint nowhere;
  nowhere.link = "no_such_link";
  EXPECT_NE(badInputMessage([&] { Model::fromUrdfFile(r.urdf_path, {nowhere}); }).find("unknown link 'no_such_link'"),
            std::string::npos);
  EXPECT_NE(badInputMessage([&] { Model::fromUrdfFile(r.urdf_path, {}); }).find("at least one operational point"),
            std::string::npos);
  compute(model, data, q7, q7);
  EXPECT_NE(badInputMessage([&] { data.result(1); }).find("no result 1"), std::string::npos);
  EXPECT_NE(badInputMessage([&] { parseModelRoute("fast"); }).find("'fast'"), std::string::npos);
  // Every one of them is also an opspace::Error of kind BadInput, and exit code 2.
  try {
    compute(model, data, nan, q7);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
  }
  EXPECT_EQ(exitCode(BadInput("x")), 2);
  EXPECT_EQ(exitCode(Singular("x")), 1);
  EXPECT_EQ(exitCode(Unsupported("x")), 1);
  EXPECT_EQ(exitCode(IoError("x")), 1);
  EXPECT_EQ(exitCode(std::runtime_error("x")), 1);
}

// Finite inputs whose results overflow (b grows like |qdot|^2, past 1e154 rad/s) are a
// numerical failure (Singular), on both routes, instead of returned as NaN: `inspect` printed "b: -nan -nan" with exit 0.
// Just below the overflow the same call gives finite, large numbers, and b scales as |qdot|^2.
TEST(ModelApi, ResultsThatOverflowAreRefusedNeverReturnedAsNaN) {
  for (ModelRoute route : {ModelRoute::Kernel, ModelRoute::Simbody}) {
    const Model model = shippedModel("panda", route);
    Data data(model);
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.3);
    std::string message;
    try {
      compute(model, data, q, Eigen::VectorXd::Constant(7, 1e160));
      ADD_FAILURE() << "no error for qdot = 1e160";
    } catch (const Singular& e) {  // a numerical failure (exit 1), never NaN
      message = e.what();
    }
    EXPECT_NE(message.find("are not finite (b, Jdot qdot"), std::string::npos) << message;
    EXPECT_NE(message.find("max |qdot| = 1e+160"), std::string::npos) << message;
    compute(model, data, q, Eigen::VectorXd::Constant(7, 1e150));
    const Eigen::VectorXd b_big = data.result().joint.b;
    EXPECT_TRUE(b_big.allFinite());
    compute(model, data, q, Eigen::VectorXd::Constant(7, 1e149));
    EXPECT_LE((b_big - 100.0 * data.result().joint.b).cwiseAbs().maxCoeff(), 1e-12 * b_big.cwiseAbs().maxCoeff());  // no norm(): its squares overflow
  }
}

}  // namespace
}  // namespace opspace::test
