// Mass properties edited in memory (RobotModel::withInertialEdit, Model::withInertialEdit),
// checked three ways:
//  * closed forms: A, b and g are linear in the inertial parameters, so scaling every mass and
//    inertia by s gives exactly s A, s b, s g (and s Lambda, s mu, s p through the kernel); a
//    payload of mass m at point c adds exactly J_v(c)^T m g_up to the gravity torques, with J_v
//    from the unedited model;
//  * the text route: the URDF rewritten with the same numbers (tests/support/
//    urdf_text_perturbation) and parsed again gives the same A, b, g to round-off, per link,
//    with a payload on a merged fixed link, on the composed macro/mini system, and with fixed
//    joints kept as welds;
//  * bad edits are refused naming the source and the link.

#include <limits>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <fstream>
#include <sstream>

#include <opspace/compute.hpp>
#include <opspace/data.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/errors.hpp>
#include <opspace/model.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"
#include "support/urdf_text_perturbation.hpp"

namespace opspace::test {
namespace {

std::string pandaXml() {
  std::ifstream in(findShippedRobot("panda").urdf_path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

JointSpaceDynamics dynamicsAt(const RobotModel& m, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  JointSpaceDynamics d;
  computeJointSpaceDynamics(m, stateAt(m, q, qd), d);
  return d;
}

// A, b and g of two models agree at random configurations and at the joint limits.
void expectSameDynamics(const RobotModel& a, const RobotModel& b, double tol, const std::string& what) {
  ASSERT_EQ(a.nq(), b.nq()) << what;
  RandomConfigurations rnd;
  for (const Eigen::VectorXd& q : rnd.sweep(a, 6)) {
    const Eigen::VectorXd qd = rnd.qdot(a, 2.0);
    const JointSpaceDynamics da = dynamicsAt(a, q, qd), db = dynamicsAt(b, q, qd);
    EXPECT_TRUE(matricesNear(da.A, db.A, tol)) << what;
    EXPECT_TRUE(matricesNear(da.b, db.b, tol, tol)) << what;
    EXPECT_TRUE(matricesNear(da.g, db.g, tol, tol)) << what;
  }
}

TEST(InertialEdit, UniformScaleScalesABAndGExactly) {
  const RobotModel exact = RobotModel::fromUrdfString(pandaXml(), "panda");
  InertialEdit e;
  e.scale = 1.25;
  const RobotModel scaled = exact.withInertialEdit(e);
  EXPECT_EQ(scaled.nq(), exact.nq());
  EXPECT_EQ(scaled.name(), exact.name());
  EXPECT_EQ(scaled.source(), exact.source());
  ASSERT_EQ(scaled.inertialEdits().size(), 1u);
  EXPECT_EQ(scaled.inertialEdits()[0].scale, 1.25);
  EXPECT_TRUE(exact.inertialEdits().empty());
  RandomConfigurations rnd;
  for (const Eigen::VectorXd& q : rnd.sweep(exact, 5)) {
    const Eigen::VectorXd qd = rnd.qdot(exact);
    const JointSpaceDynamics a = dynamicsAt(exact, q, qd), b = dynamicsAt(scaled, q, qd);
    EXPECT_TRUE(matricesNear(b.A, 1.25 * a.A, 1e-13));
    EXPECT_TRUE(matricesNear(b.g, 1.25 * a.g, 1e-13));
    EXPECT_TRUE(matricesNear(b.b, 1.25 * a.b, 1e-12));
    EXPECT_FALSE(matricesNear(b.A, a.A, 1e-3)) << "the edit changed nothing: the test cannot tell";
  }
}

// Model::withInertialEdit compiles the kernel again: a kernel kept from the unedited robot would
// give the old Lambda.
TEST(InertialEdit, ModelWithEditRecompilesTheKernel) {
  const OperationalPoint hand = pointOn("panda_link8", Eigen::Vector3d(0, 0, 0.1));
  const Model model = Model::fromUrdfString(pandaXml(), "panda", {hand});
  ASSERT_EQ(model.route(), ModelRoute::Kernel);
  InertialEdit e;
  e.scale = 0.8;
  const Model light = model.withInertialEdit(e);
  EXPECT_EQ(light.route(), ModelRoute::Kernel);
  EXPECT_EQ(light.pointCount(), 1);
  EXPECT_FALSE(light.sameAs(model));
  Data d0(model), d1(light);
  RandomConfigurations rnd;
  for (const Eigen::VectorXd& q : rnd.sweep(model.robot(), 4)) {
    const Eigen::VectorXd qd = rnd.qdot(model.robot());
    compute(model, d0, q, qd);
    compute(light, d1, q, qd);
    const OperationalSpaceModel &r0 = d0.result(0), &r1 = d1.result(0);
    EXPECT_TRUE(matricesNear(r1.task.J, r0.task.J, 1e-14));
    EXPECT_TRUE(matricesNear(r1.Lambda_inv, r0.Lambda_inv / 0.8, 1e-12));
    ASSERT_EQ(r1.singular, r0.singular);
    if (r0.singular) continue;
    EXPECT_TRUE(matricesNear(*r1.Lambda, 0.8 * *r0.Lambda, 1e-9));
    EXPECT_TRUE(matricesNear(*r1.mu, 0.8 * *r0.mu, 1e-9, 1e-9));
    EXPECT_TRUE(matricesNear(*r1.p, 0.8 * *r0.p, 1e-9, 1e-9));
    EXPECT_TRUE(matricesNear(*r1.Jbar, *r0.Jbar, 1e-9, 1e-9)) << "J-bar is invariant under a uniform mass scale";
  }
}

TEST(InertialEdit, PayloadAddsItsWeight) {
  const RobotModel exact = RobotModel::fromUrdfString(pandaXml(), "panda");
  InertialEdit e;
  e.point_masses.push_back({"panda_link8", 1.5, Eigen::Vector3d(0, 0, 0.1)});  // link8 is welded to link7
  const RobotModel loaded = exact.withInertialEdit(e);
  RandomConfigurations rnd;
  const OperationalPoint at_payload = pointOn("panda_link8", Eigen::Vector3d(0, 0, 0.1), TaskSelection::position());
  for (const Eigen::VectorXd& q : rnd.sweep(exact, 5)) {
    const SimTK::State se = stateAt(exact, q), sl = stateAt(loaded, q);
    const Eigen::MatrixXd Jv = osmAt(exact, se, at_payload).task.J;
    const Eigen::VectorXd expected = computeGravityForces(exact, se) + Jv.transpose() * (1.5 * Eigen::Vector3d(0, 0, 9.81));
    EXPECT_TRUE(matricesNear(computeGravityForces(loaded, sl), expected, 1e-9, 1e-9));
    // And the payload's inertia: A grows by m Jv^T Jv plus the sphere's rotational part, which
    // is positive semi-definite and tiny (2/5 m r^2 = 6e-5 kg m^2).
    const Eigen::MatrixXd dA = dynamicsAt(loaded, q, Eigen::VectorXd::Zero(7)).A - dynamicsAt(exact, q, Eigen::VectorXd::Zero(7)).A -
                               1.5 * Jv.transpose() * Jv;
    EXPECT_LT(dA.norm(), 1e-3);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(dA).eigenvalues().minCoeff(), -1e-12);
  }
  InertialEdit none;
  none.point_masses.push_back({"panda_link8", 0.0, Eigen::Vector3d::Zero()});
  EXPECT_TRUE(none.isIdentity());
  expectSameDynamics(exact.withInertialEdit(none), exact, 0.0, "a zero payload");
}

TEST(InertialEdit, PerLinkScalesAndPayloadMatchTheRewrittenUrdf) {
  const std::string xml = pandaXml();
  for (FixedJointPolicy policy : {FixedJointPolicy::Merge, FixedJointPolicy::Weld}) {
    ModelOptions options;
    options.fixed_joints = policy;
    const RobotModel base = RobotModel::fromUrdfString(xml, "panda", options);
    InertialEdit e;
    e.scale = 1.1;
    e.link_scales = {{"panda_link4", 2.0}, {"panda_link7", 0.5}, {"panda_link4", 1.5}};
    e.point_masses.push_back({"panda_link8", 0.7, Eigen::Vector3d(0.01, -0.02, 0.1)});
    // The text route: each factor written into the URDF in turn, the payload as a welded link.
    std::string text = xml;
    InertialPerturbation step;
    step.mass_scale = 1.1;
    text = rewriteInertialParameters(text, "panda", step);
    for (const auto& [link, f] : e.link_scales) {
      step = InertialPerturbation{};
      step.mass_scale = f;
      step.scaled_link = link;
      text = rewriteInertialParameters(text, "panda", step);
    }
    step = InertialPerturbation{};
    step.payload_link = "panda_link8";
    step.payload_mass = 0.7;
    step.payload_point = Eigen::Vector3d(0.01, -0.02, 0.1);
    text = rewriteInertialParameters(text, "panda", step);
    const RobotModel rewritten = RobotModel::fromUrdfString(text, "panda rewritten", options);
    const std::string what = policy == FixedJointPolicy::Merge ? "merged fixed joints" : "welded fixed joints";
    expectSameDynamics(base.withInertialEdit(e), rewritten, 1e-12, what);
    // Edits accumulate: the same edit in two steps is the same model.
    InertialEdit first, second;
    first.scale = 1.1;
    first.link_scales = {{"panda_link4", 2.0}};
    second.link_scales = {{"panda_link7", 0.5}, {"panda_link4", 1.5}};
    second.point_masses = e.point_masses;
    const RobotModel twice = base.withInertialEdit(first).withInertialEdit(second);
    EXPECT_EQ(twice.inertialEdits().size(), 2u);
    expectSameDynamics(twice, rewritten, 1e-12, what + ", in two steps");
    // Mutation: the per-link factors ignored, as a wrong edit would do, is far from the text route.
    InertialEdit scale_only;
    scale_only.scale = 1.1;
    scale_only.point_masses = e.point_masses;
    const RobotModel wrong = base.withInertialEdit(scale_only);
    const Eigen::VectorXd q = RandomConfigurations().q(base);
    EXPECT_FALSE(matricesNear(dynamicsAt(wrong, q, Eigen::VectorXd::Zero(7)).A, dynamicsAt(rewritten, q, Eigen::VectorXd::Zero(7)).A, 1e-3));
  }
}

// The composed macro/mini system: the mini's links scaled (a mini-mass-ratio sweep) in memory
// against the mini's own URDF rewritten and composed again.
TEST(InertialEdit, MiniMassRatioOnTheComposedSystemMatchesTheRewrittenMini) {
  for (const char* name : {"planar_3r_on_3r", "spatial_3r_on_puma"}) {
    ShippedMacroMini shipped = findShippedMacroMini(name);
    const MacroMiniModel mm = loadMacroMini(shipped);
    InertialEdit e;
    for (const std::string& link : mm.model->linkNames())
      if (link.rfind(MacroMiniSystem::kMiniPrefix, 0) == 0) e.link_scales.emplace_back(link, 3.0);
    ASSERT_FALSE(e.link_scales.empty());
    InertialPerturbation p;
    p.mass_scale = 3.0;
    shipped.spec.mini_urdf_xml = rewriteInertialParameters(shipped.spec.mini_urdf_xml, shipped.spec.mini_source, p);
    const MacroMiniModel rewritten = loadMacroMini(shipped);
    expectSameDynamics(mm.model->withInertialEdit(e), *rewritten.model, 1e-12, name);
    // The mini-mini block of A scales by 3 exactly: only the mini's links move with its coordinates.
    const Eigen::VectorXd q = RandomConfigurations().q(*mm.model);
    const Eigen::MatrixXd A0 = dynamicsAt(*mm.model, q, Eigen::VectorXd::Zero(mm.model->nv())).A;
    const Eigen::MatrixXd A1 = dynamicsAt(*rewritten.model, q, Eigen::VectorXd::Zero(mm.model->nv())).A;
    for (int i : mm.partition.mini)
      for (int j : mm.partition.mini) EXPECT_NEAR(A1(i, j), 3.0 * A0(i, j), 1e-12 * (1 + std::abs(A0(i, j)))) << name;
  }
}

TEST(InertialEdit, BadEditsAreRefusedNamingTheSourceAndTheLink) {
  const RobotModel panda = RobotModel::fromUrdfString(pandaXml(), "panda.urdf");
  auto refused = [&](const InertialEdit& e, const std::string& message) {
    try {
      (void)panda.withInertialEdit(e);
      ADD_FAILURE() << "accepted; expected: " << message;
    } catch (const BadInput& err) {
      const std::string what = err.what();
      EXPECT_NE(what.find("panda.urdf: inertial edit: "), std::string::npos) << what;
      EXPECT_NE(what.find(message), std::string::npos) << what;
    }
  };
  InertialEdit e;
  e.scale = 0.0;
  refused(e, "the mass scale must be positive and finite");
  e.scale = std::nan("");
  refused(e, "the mass scale must be positive and finite");
  e.scale = std::numeric_limits<double>::infinity();
  refused(e, "the mass scale must be positive and finite");
  e = InertialEdit{};
  e.link_scales = {{"hand", 2.0}};
  refused(e, "link 'hand' does not exist (links: panda_link0, panda_link1");
  e.link_scales = {{"panda_link3", -1.0}};
  refused(e, "the mass scale of link 'panda_link3' must be positive");
  e = InertialEdit{};
  e.point_masses.push_back({"hand", 1.0, Eigen::Vector3d::Zero()});
  refused(e, "link 'hand' does not exist");
  e.point_masses = {{"panda_link8", -1.0, Eigen::Vector3d::Zero()}};
  refused(e, "the point mass on link 'panda_link8' must be >= 0");
  e.point_masses = {{"panda_link8", 1.0, Eigen::Vector3d(0, std::numeric_limits<double>::quiet_NaN(), 0)}};
  refused(e, "the point of the mass on link 'panda_link8' is not finite");
  e.point_masses = {{"panda_link0", 1.0, Eigen::Vector3d::Zero()}};  // the root: an edit would change nothing
  refused(e, "link 'panda_link0' is fixed to the base");
  e = InertialEdit{};
  e.link_scales = {{"panda_link0", 2.0}};
  refused(e, "link 'panda_link0' is fixed to the base");
}

}  // namespace
}  // namespace opspace::test
