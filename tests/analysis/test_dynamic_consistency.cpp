// Theorem 1 (analysis/dynamic_consistency) on every shipped robot over seeded sweeps that
// include joint limits: Jbar is a generalized inverse satisfying eq. 20 to round-off; every
// other generalized inverse violates eq. 20 in proportion to its distance from Jbar; Jbar dx
// is the minimum-kinetic-energy solution (KKT route); J+ and DLS leak into the task.

#include <gtest/gtest.h>

#include <iostream>

#include <opspace/analysis/dynamic_consistency.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

class Theorem1 : public ::testing::TestWithParam<std::string> {};

TEST_P(Theorem1, HoldsOverASeededSweep) {
  const opspace::ShippedRobot robot = findShippedRobot(GetParam());
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn(robot.tip, robot.point, TaskSelection::parse(robot.task));
  RandomConfigurations rnd;
  int checked = 0;
  double worst_eq20 = 0, worst_gen = 0, worst_energy = 0, best_pinv = 1e300, best_dls = 1e300;
  for (const Eigen::VectorXd& q : rnd.sweep(model, 20)) {
    const SimTK::State s = stateAt(model, q, rnd.qdot(model));
    const OperationalSpaceModel osm = osmAt(model, s, point);
    if (osm.singular) continue;
    const DynamicConsistencyReport r = checkDynamicConsistency(osm);
    EXPECT_TRUE(r.passed()) << GetParam() << " eq20 " << r.eq20 << " gen " << r.generalized_inverse << " energy "
                            << r.minimum_energy << " tol " << r.tolerance << " / " << r.energy_tolerance;
    worst_eq20 = std::max(worst_eq20, r.eq20);
    worst_gen = std::max(worst_gen, r.generalized_inverse);
    worst_energy = std::max(worst_energy, r.minimum_energy);
    if (r.n > r.m) {
      ASSERT_EQ(r.uniqueness.size(), 8u);
      for (const auto& u : r.uniqueness) {
        EXPECT_GE(u.eq20_residual, 0.5 * r.uniqueness_slope * u.distance) << "a J# far from Jbar satisfied eq. 20";
        EXPECT_GT(u.eq20_residual, 1e3 * r.eq20) << "distance " << u.distance;
      }
      // The alternatives leak: orders of magnitude above Jbar's round-off.
      EXPECT_GT(r.eq20_pseudo_inverse, 1e6 * std::max(r.eq20, 1e-16));
      EXPECT_GT(r.eq20_damped, 1e6 * std::max(r.eq20, 1e-16));
      best_pinv = std::min(best_pinv, r.eq20_pseudo_inverse);
      best_dls = std::min(best_dls, r.eq20_damped);
    }
    ++checked;
  }
  EXPECT_GE(checked, 15);
  std::cout << "[ " << GetParam() << ": " << checked << " configurations; worst |J Jbar - I| " << worst_gen
            << ", worst eq. 20 (Jbar) " << worst_eq20 << ", worst min-energy " << worst_energy;
  if (best_pinv < 1e300) std::cout << ", smallest eq. 20 (J+) " << best_pinv << ", (DLS) " << best_dls;
  std::cout << " ]\n";
}

INSTANTIATE_TEST_SUITE_P(AllShipped, Theorem1,
                         ::testing::Values("puma560", "stanford_arm", "panda", "planar_2r", "planar_3r"));

TEST(Theorem1, PositionTaskOnTheSevenDofArm) {
  // A 3-D task leaves four null-space directions: the uniqueness sweep has room to move.
  const opspace::ShippedRobot robot = findShippedRobot("panda");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn(robot.tip, Eigen::Vector3d(0, 0, 0.1), TaskSelection::position());
  const OperationalSpaceModel osm = osmAt(model, stateAt(model, robot.nominal_q), point);
  const DynamicConsistencyReport r = checkDynamicConsistency(osm);
  EXPECT_TRUE(r.passed());
  ASSERT_EQ(r.uniqueness.size(), 8u);
  // Residual grows linearly with the distance: the ratio stays within [slope, upper] bounds.
  for (const auto& u : r.uniqueness) EXPECT_GE(u.eq20_residual / u.distance, r.uniqueness_slope * 0.999);
  EXPECT_THROW(checkDynamicConsistency(OperationalSpaceModel{}), std::logic_error);
}

}  // namespace
}  // namespace opspace::test
