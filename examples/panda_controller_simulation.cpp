// A sampled operational-space controller (paper §3-§4) on the Panda in simulation: the flange
// point tracks a 5 cm circle while holding its orientation, the null space holds a posture,
// the slow layer (Lambda, mu, p, N^T) runs at 200 Hz and the servo at 1 kHz, and the plant is
// integrated by SUNDIALS CVODE (Adams) between the ticks.
//
//   panda_controller_simulation [DURATION_S]
//
// Prints the tracking error every 0.25 s and the worst error after the first period.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>

#include <opspace/control/operational_space_controller.hpp>
#include <opspace/opspace.hpp>
#include <opspace/sim/simulation.hpp>

int main(int argc, char** argv) {
  try {
    const double duration = argc > 1 ? std::stod(argv[1]) : 2.0;
    if (!(duration > 0 && duration <= 60)) throw opspace::BadInput("DURATION_S must be in (0, 60]");
    const std::string urdf = (opspace::dataDirectory() / "systems/models/panda.urdf").string();
    opspace::OperationalPoint point;
    point.link = "panda_link8";
    point.p_L = Eigen::Vector3d(0, 0, 0.1);
    const opspace::Model model = opspace::Model::fromUrdfFile(urdf, {point});
    opspace::Data data(model);

    Eigen::VectorXd q0(7);
    q0 << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
    const Eigen::VectorXd qdot0 = Eigen::VectorXd::Zero(7);
    opspace::compute(model, data, q0, qdot0);
    const Eigen::Vector3d p0 = data.result().task.p_BP;
    const Eigen::Matrix3d R0 = data.result().task.R_BL;

    // A circle of radius 5 cm in the base's y-z plane through the start point, period 2 s.
    const Eigen::Vector3d center = p0 - Eigen::Vector3d(0, 0.05, 0);
    opspace::OperationalSpaceGains gains;  // kp = 400, kv = 40: critically damped, 20 rad/s
    auto controller = std::make_shared<opspace::OperationalSpaceController>(
        point, opspace::circleTrajectory(center, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 0.05, 2.0, R0, 0.0),
        gains);
    controller->setRates(1e-3, 5e-3);  // servo 1 kHz, dynamic parameters 200 Hz

    opspace::SimulationOptions options;
    options.duration = duration;
    options.output_period = 0.01;
    options.integrator.kind = opspace::IntegratorKind::CvodeAdams;
    opspace::Simulation sim(model.robot(), q0, qdot0, options);
    sim.setController(controller);
    double worst = 0, next_print = 0;
    std::cout << std::fixed << std::setprecision(6);
    sim.setRecorder([&](const opspace::Sample& s) {
      const double e = controller->lastError().head<3>().norm();
      if (s.t >= 1.0) worst = std::max(worst, e);
      if (s.t + 1e-9 >= next_print) {
        std::cout << "t = " << s.t << " s   |position error| = " << e << " m\n";
        next_print += 0.25;
      }
    });
    const opspace::SimulationResult result = sim.run();
    if (!result.completed) throw std::runtime_error("the simulation stopped: " + result.message);
    std::cout << "worst |position error| after 1 s: " << worst << " m (route " << model.describeRoute() << ")\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "panda_controller_simulation: " << e.what() << "\n";
    return opspace::exitCode(e);
  }
}
