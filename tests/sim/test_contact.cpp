// Compliant contact and the force/torque sensor: a 2 kg pad on a vertical slider falls onto a
// plane and onto a sphere; at rest the contact force and the penetration match the analytic
// equilibrium, and the sensor reads the weight. Also the sensor's noise and filter.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <cmath>

#include <opspace/sim/contact.hpp>
#include <opspace/sim/simulation.hpp>
#include "support/matrix_compare.hpp"

namespace opspace::test {
namespace {

constexpr double kMass = 2.0, kG = 9.81, kK = 2e4;

const char* kSlider = R"(<robot name="slider">
  <link name="world"/>
  <link name="pad">
    <inertial><origin xyz="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="z" type="prismatic">
    <parent link="world"/><child link="pad"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="100" velocity="10"/>
  </joint>
</robot>)";

struct Rest {
  double z;
  Eigen::VectorXd wrench;
};

Rest settle(const ContactSurface& surface, const Eigen::Vector3d& point, double z0) {
  auto contact = ContactModel::create({surface}, {ContactPoints{"pad", {point}}});
  ModelOptions options;
  options.extensions.push_back(contact->extension());
  const RobotModel model = RobotModel::fromUrdfString(kSlider, "slider", options);
  SimulationOptions sim_options;
  sim_options.duration = 1.5;
  sim_options.output_period = 0.1;
  sim_options.integrator.kind = IntegratorKind::CvodeBdf;
  sim_options.integrator.rtol = 1e-10;
  sim_options.integrator.atol = 1e-12;
  Simulation sim(model, Eigen::VectorXd::Constant(1, z0), Eigen::VectorXd::Zero(1), sim_options);
  auto sensor = std::make_shared<ForceSensor>(contact, ForceSensorSpec{"pad", Eigen::Vector3d::Zero(), false});
  sim.setController(std::make_shared<ZeroTorqueController>());
  sim.setSensor([sensor](const SimTK::State& s) { return sensor->read(s, 1e-3); });
  Rest rest;
  sim.setRecorder([&](const Sample& s) {
    rest.z = model.q(s.state)(0);
    rest.wrench = s.wrench;
  });
  const SimulationResult r = sim.run();
  EXPECT_TRUE(r.completed) << r.message;
  return rest;
}

TEST(Contact, PlaneStaticEquilibriumMatchesTheAnalyticValue) {
  ContactSurface plane;
  plane.name = "floor";
  plane.stiffness = kK;
  plane.damping = 2 * std::sqrt(kK * kMass);  // critically damped
  const Rest rest = settle(plane, Eigen::Vector3d::Zero(), 0.01);
  // k delta = m g  =>  z = -m g / k.
  EXPECT_NEAR(rest.z, -kMass * kG / kK, 1e-10);
  ASSERT_EQ(rest.wrench.size(), 6);
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(6);
  expected(2) = kMass * kG;
  EXPECT_TRUE(matricesNear(rest.wrench, expected, 1e-9, 1e-9));
}

TEST(Contact, SphereStaticEquilibriumMatchesTheAnalyticValue) {
  // A point 0.1 m off the slider axis rests on a sphere of radius 0.5 centred 0.5 m below the
  // origin. At rest k (R - d) n_z = m g with d = |p - c|, n = (p - c) / d; the slider takes the
  // lateral component. Solve the scalar equation for z by bisection (the independent route).
  ContactSurface sphere;
  sphere.name = "ball";
  sphere.shape = ContactSurface::Shape::Sphere;
  sphere.center = Eigen::Vector3d(0, 0, -0.5);
  sphere.radius = 0.5;
  sphere.stiffness = kK;
  sphere.damping = 2 * std::sqrt(kK * kMass);
  const double x = 0.1;
  auto residual = [&](double z) {
    const double dz = z + 0.5, d = std::hypot(x, dz);
    return kK * (0.5 - d) * dz / d - kMass * kG;
  };
  double lo = -0.1, hi = 0.0;  // residual(lo) > 0 (deep), residual(hi) < 0 (just touching)
  for (int i = 0; i < 200; ++i) (residual(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
  const double z_eq = 0.5 * (lo + hi);
  const Rest rest = settle(sphere, Eigen::Vector3d(x, 0, 0), 0.0);
  EXPECT_NEAR(rest.z, z_eq, 1e-10);
  // The sensor: the full contact force (normal along p - c), lateral part included.
  const double dz = z_eq + 0.5, d = std::hypot(x, dz), fn = kK * (0.5 - d);
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(6);
  expected(0) = fn * x / d;
  expected(2) = fn * dz / d;
  expected(4) = -x * expected(2);  // moment about the link origin: (x, 0, 0) x f
  EXPECT_NEAR(expected(2), kMass * kG, 1e-6);
  EXPECT_TRUE(matricesNear(rest.wrench, expected, 1e-8, 1e-8));
}

TEST(Contact, NoAdhesionAndBadSurfacesAreRejected) {
  ContactSurface bad;
  bad.normal = Eigen::Vector3d::Zero();
  EXPECT_THROW(ContactModel::create({bad}, {ContactPoints{"pad", {Eigen::Vector3d::Zero()}}}), std::invalid_argument);
  ContactSurface ball;
  ball.shape = ContactSurface::Shape::Sphere;
  ball.radius = -1;
  EXPECT_THROW(ContactModel::create({ball}, {ContactPoints{"pad", {Eigen::Vector3d::Zero()}}}), std::invalid_argument);
  ContactSurface plane;
  EXPECT_THROW(ContactModel::create({plane}, {ContactPoints{"pad", {}}}), std::invalid_argument);
  // A point moving out of the surface fast: the damper would pull; the force is clipped to 0.
  auto contact = ContactModel::create({plane}, {ContactPoints{"pad", {Eigen::Vector3d::Zero()}}});
  ModelOptions options;
  options.extensions.push_back(contact->extension());
  const RobotModel model = RobotModel::fromUrdfString(kSlider, "slider", options);
  SimTK::State s = model.defaultState();
  model.setState(s, Eigen::VectorXd::Constant(1, -1e-4), Eigen::VectorXd::Constant(1, 5.0));
  EXPECT_EQ(contact->wrenchOnLink(s, "pad", Eigen::Vector3d::Zero(), false)(2), 0.0);
  model.setState(s, Eigen::VectorXd::Constant(1, -1e-4), Eigen::VectorXd::Constant(1, -0.01));
  EXPECT_NEAR(contact->wrenchOnLink(s, "pad", Eigen::Vector3d::Zero(), false)(2),
              plane.stiffness * 1e-4 + plane.damping * 0.01, 1e-9);
  EXPECT_NEAR(contact->potentialEnergy(s), 0.5 * plane.stiffness * 1e-8, 1e-15);
  // The unknown link of a sensor is named.
  EXPECT_THROW(contact->wrenchOnLink(s, "hand", Eigen::Vector3d::Zero(), false), std::invalid_argument);
}

TEST(ForceSensor, NoiseIsSeededAndTheFilterConvergesToTheMean) {
  ContactSurface plane;
  auto contact = ContactModel::create({plane}, {ContactPoints{"pad", {Eigen::Vector3d::Zero()}}});
  ModelOptions options;
  options.extensions.push_back(contact->extension());
  const RobotModel model = RobotModel::fromUrdfString(kSlider, "slider", options);
  SimTK::State s = model.defaultState();
  model.setState(s, Eigen::VectorXd::Constant(1, -1e-3), Eigen::VectorXd::Zero(1));
  const double truth = plane.stiffness * 1e-3;
  ForceSensorSpec spec{"pad", Eigen::Vector3d::Zero(), true, 2.0, 0.1, 5.0, 42};
  ForceSensor a(contact, spec), b(contact, spec);
  double mean = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd ra = a.read(s, 1e-3), rb = b.read(s, 1e-3);
    EXPECT_EQ(ra, rb);  // same seed, same readings
    if (k >= n / 2) mean += ra(2) / (n / 2);
  }
  // Filtered white noise: the mean of the filtered output converges to the true force.
  EXPECT_NEAR(mean, truth, 0.05);
}

}  // namespace
}  // namespace opspace::test
