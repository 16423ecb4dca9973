// Perturbed models for robustness studies: A and g are linear in the inertial parameters, so
// scaling every mass and inertia by s scales them by exactly s (b too); a payload of mass m at
// point c adds exactly J_v(c)^T m g_up to the gravity torques, with J_v from the unperturbed
// model.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <opspace/model/urdf_perturbation.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

std::string pandaXml() {
  std::ifstream in(findShippedRobot("panda").urdf_path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(UrdfPerturbation, MassScaleScalesAAndGExactly) {
  const std::string xml = pandaXml();
  const RobotModel exact = RobotModel::fromUrdfString(xml, "panda");
  InertialPerturbation p;
  p.mass_scale = 1.25;
  const RobotModel scaled = RobotModel::fromUrdfString(perturbInertialParameters(xml, "panda", p), "panda x1.25");
  RandomConfigurations rnd;
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd q = rnd.q(exact), qd = rnd.qdot(exact);
    JointSpaceDynamics a, b;
    computeJointSpaceDynamics(exact, stateAt(exact, q, qd), a);
    computeJointSpaceDynamics(scaled, stateAt(scaled, q, qd), b);
    EXPECT_TRUE(matricesNear(b.A, 1.25 * a.A, 1e-13));
    EXPECT_TRUE(matricesNear(b.g, 1.25 * a.g, 1e-13));
    EXPECT_TRUE(matricesNear(b.b, 1.25 * a.b, 1e-12));
  }
}

TEST(UrdfPerturbation, PayloadAddsItsWeight) {
  const std::string xml = pandaXml();
  const RobotModel exact = RobotModel::fromUrdfString(xml, "panda");
  InertialPerturbation p;
  p.payload_link = "panda_link8";
  p.payload_mass = 1.5;
  p.payload_point = Eigen::Vector3d(0, 0, 0.1);
  const RobotModel loaded = RobotModel::fromUrdfString(perturbInertialParameters(xml, "panda", p), "panda + 1.5 kg");
  EXPECT_EQ(loaded.nq(), exact.nq());
  RandomConfigurations rnd;
  const OperationalPoint at_payload = pointOn("panda_link8", p.payload_point, TaskSelection::position());
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd q = rnd.q(exact);
    const SimTK::State se = stateAt(exact, q), sl = stateAt(loaded, q);
    // The payload's gravity torque: J_v^T (m g_up) at its point, with J_v from the exact model.
    const Eigen::MatrixXd Jv = osmAt(exact, se, at_payload).task.J;
    const Eigen::VectorXd expected = computeGravityForces(exact, se) + Jv.transpose() * (1.5 * Eigen::Vector3d(0, 0, 9.81));
    EXPECT_TRUE(matricesNear(computeGravityForces(loaded, sl), expected, 1e-9, 1e-9));
  }
  InertialPerturbation bad;
  bad.payload_link = "hand";
  bad.payload_mass = 1;
  EXPECT_THROW(perturbInertialParameters(xml, "panda", bad), std::invalid_argument);
  bad = InertialPerturbation{};
  bad.mass_scale = 0;
  EXPECT_THROW(perturbInertialParameters(xml, "panda", bad), std::invalid_argument);
  EXPECT_THROW(perturbInertialParameters("<robot", "broken", InertialPerturbation{}), std::invalid_argument);
}

}  // namespace
}  // namespace opspace::test
