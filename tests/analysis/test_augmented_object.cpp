// Theorem 3 (analysis/augmented_object): the augmented object's Lambda, mu and p by addition of
// the arms' and the object's terms (eqs. 33-36), against Simbody's constrained dynamics of the
// real closed chain (unit wrenches at the operational point, zero joint torques), on every
// shipped multi-arm system; assembly from a desired object pose, and the unreachable grasp.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <iostream>

#include <opspace/analysis/augmented_object.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/dynamics/augmented_object_model.hpp>
#include "support/matrix_compare.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

TEST(Theorem3, AdditiveAugmentedObjectEqualsTheConstrainedDynamics) {
  for (const auto& shipped : loadShippedMultiArm()) {
    const AugmentedObjectAnalysis analysis(shipped.spec, shipped.task, shipped.gravity);
    const RobotModel& model = analysis.model();
    RandomConfigurations rnd;
    Eigen::VectorXd q = assembleMultiArm(model, analysis.system(), shipped.spec, shipped.R_WO, shipped.p_WO);
    double worst_L = 0, worst_mu = 0, worst_p = 0;
    for (int k = 0; k < 8; ++k) {
      // Object poses around the nominal one (in the plane for planar systems).
      // Drawn last to first: the order gcc evaluated the constructor's arguments in (unspecified).
      const double dz = shipped.spec.object.planar ? 0 : rnd.uniform(-0.05, 0.05);
      const double dy = rnd.uniform(-0.1, 0.1), dx = rnd.uniform(-0.1, 0.1);
      Eigen::Vector3d dp(dx, dy, dz);
      const double yaw = rnd.uniform(-0.2, 0.2);
      const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * shipped.R_WO;
      MultiArmSpec guess = shipped.spec;  // start each arm from the last solution
      q = assembleMultiArm(model, analysis.system(), guess, R, shipped.p_WO + dp);
      Eigen::VectorXd qdot(model.nv());
      for (Eigen::Index i = 0; i < qdot.size(); ++i) qdot(i) = rnd.uniform(-1, 1);
      const AugmentedObjectReport r = analysis.at(q, qdot);
      ASSERT_FALSE(r.singular_arm) << shipped.name;
      EXPECT_LT(r.constraint_error, 1e-10);
      const double tol = 1e-13 * r.cond_Lambda * 100;
      EXPECT_LT(r.lambda_error, tol) << shipped.name;
      EXPECT_LT(r.mu_error, tol) << shipped.name;
      EXPECT_LT(r.p_error, tol) << shipped.name;
      EXPECT_GT(r.constrained.p.norm(), 1.0) << shipped.name;  // gravity does work: p is not trivially 0
      // Additivity is not trivial either: every arm contributes to Lambda.
      for (const auto& arm : r.arms) EXPECT_GT(arm.Lambda.norm(), 1e-3 * r.object.Lambda.norm());
      // The toolkit's block route (the controllers' model) equals both.
      SimTK::State st = model.defaultState();
      model.setState(st, q, qdot);
      model.system().projectU(st, 1e-13);
      model.system().realize(st, SimTK::Stage::Velocity);
      const AugmentedObjectModel blocks = computeAugmentedObjectModel(model, st, shipped.spec, analysis.system(), shipped.task);
      EXPECT_TRUE(matricesNear(blocks.total.Lambda, r.constrained.Lambda, tol)) << shipped.name;
      EXPECT_TRUE(matricesNear(blocks.total.mu, r.additive.mu, 1e-12, 1e-12)) << shipped.name;
      EXPECT_TRUE(matricesNear(blocks.total.p, r.constrained.p, tol)) << shipped.name;
      worst_L = std::max(worst_L, r.lambda_error);
      worst_mu = std::max(worst_mu, r.mu_error);
      worst_p = std::max(worst_p, r.p_error);
    }
    std::cout << shipped.name << ": relative differences Lambda " << worst_L << ", mu " << worst_mu << ", p " << worst_p << "\n";
  }
}

TEST(Theorem3, UnreachableGraspAndBadSpecsAreReported) {
  const ShippedMultiArm shipped = findShippedMultiArm("two_planar_3r");
  const AugmentedObjectAnalysis analysis(shipped.spec, shipped.task);
  try {
    assembleMultiArm(analysis.model(), analysis.system(), shipped.spec, shipped.R_WO, Eigen::Vector3d(6.0, 0, 0));
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is unreachable at this object pose"), std::string::npos) << e.what();
  }
  // A guess from which Simbody's Assembler lands on the weld's half-turn alias (zero weld
  // error, the tip turned by pi about the grasp's x axis) is caught and named.
  ShippedMultiArm pandas = findShippedMultiArm("two_panda");
  pandas.spec.arms[1].q_guess << 0.6, 0.3, 0.0, -1.8, -1.2, 1.5, 0.0;
  const AugmentedObjectAnalysis flipped(pandas.spec, pandas.task);
  try {
    assembleMultiArm(flipped.model(), flipped.system(), pandas.spec, pandas.R_WO, pandas.p_WO);
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("half-turn alias"), std::string::npos) << e.what();
  }
  MultiArmSpec one = shipped.spec;
  one.arms.resize(1);
  EXPECT_THROW(composeMultiArm(one), std::invalid_argument);
  MultiArmSpec bad_tip = shipped.spec;
  bad_tip.arms[1].tip_link = "hand";
  try {
    composeMultiArm(bad_tip);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("arm2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no tip link 'hand'"), std::string::npos) << e.what();
  }
  MultiArmSpec bad_guess = shipped.spec;
  bad_guess.arms[0].q_guess.resize(2);
  EXPECT_THROW(composeMultiArm(bad_guess), std::invalid_argument);
  MultiArmSpec heavy = shipped.spec;
  heavy.object.mass = -1;
  EXPECT_THROW(composeMultiArm(heavy), std::invalid_argument);
  EXPECT_THROW(findShippedMultiArm("nope"), std::invalid_argument);
}

}  // namespace
}  // namespace opspace::test
