// Control through kinematic singularities (paper section 5.3; toolkit/control/singularity_control).
#include <Simbody.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "control/singularity_control.hpp"
#include "opspace/inverse_kinematics.hpp"
#include "opspace/task_jacobian.hpp"
#include "shipped_robots.hpp"
#include "sim/simulation.hpp"
#include "support/model_state.hpp"

namespace opspace::test {
namespace {

struct CrossingRun {
  bool completed = false;
  std::string message;
  double peak_tau = 0, peak_step = 0, transition_step = 0, peak_perp = 0, final_s = 0, min_abs_s = 1e9;
  bool finite = true;
  std::vector<NeighbourhoodEvent> events;
  Eigen::VectorXd q_end;
};

// The line from the pose of qa to the pose of qb (or, with through_qa, the line whose midpoint is
// the pose of qa: it starts at the reflection of qb's pose through qa's, solved by IK).
CrossingRun crossing(const std::string& robot_name, const OperationalPoint& point, const Eigen::VectorXd& qa_in,
             const Eigen::VectorXd& qb, bool back, SingularityControlOptions opt, double T_move, double duration, bool through_qa = false) {
  const auto robot = findShippedRobot(robot_name);
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  TaskKinematics ka, kb;
  Eigen::VectorXd qa = qa_in;
  computeTaskKinematics(model, stateAt(model, qa), point, ka);
  computeTaskKinematics(model, stateAt(model, qb), point, kb);
  if (through_qa) {
    const Eigen::Vector3d p0 = 2 * ka.p_BP - kb.p_BP;
    const Eigen::Matrix3d R0 = ka.R_BL * kb.R_BL.transpose() * ka.R_BL;
    qa = solveInverseKinematics(model, point, p0, R0, 2 * qa - qb).q;
    computeTaskKinematics(model, stateAt(model, qa), point, ka);
  }
  opt.robot = robot_name;
  auto ctrl = std::make_shared<SingularityController>(point, lineTrajectory(ka.p_BP, ka.R_BL, kb.p_BP, kb.R_BL, 0.2, T_move, back, 0.3), opt);
  SimulationOptions so;
  so.duration = duration;
  so.output_period = 0.001;
  so.integrator.kind = IntegratorKind::CvodeBdf;
  so.integrator.rtol = 1e-8;
  so.integrator.atol = 1e-10;
  Simulation sim(model, qa, Eigen::VectorXd::Zero(model.nv()), so);
  sim.setController(ctrl);
  CrossingRun r;
  sim.setRecorder([&](const Sample& smp) {
    r.finite = r.finite && smp.tau.allFinite() && model.q(smp.state).allFinite();
    const auto f = analyticFactor(robot_name, opt.factor, model.q(smp.state));
    r.min_abs_s = std::min(r.min_abs_s, std::abs(f.value));
    r.final_s = f.value;
    r.q_end = model.q(smp.state);
  });
  const auto res = sim.run();
  r.completed = res.completed;
  r.message = res.message;
  r.peak_tau = ctrl->peakTorque();
  r.peak_step = ctrl->peakTorqueStep();
  r.transition_step = ctrl->peakTransitionStep();
  r.peak_perp = ctrl->peakPerpendicularError();
  r.events = ctrl->events();
  return r;
}

TEST(SingularityControl, Explore) {
  for (const char* factor : {"wrist", "elbow"}) {
    const auto robot = findShippedRobot("puma560");
    Eigen::VectorXd qa = robot.nominal_q, qb = robot.nominal_q;
    bool back = false;
    if (std::string(factor) == "wrist") {
      qa(4) = 0.0; qb(4) = -0.35; qb(0) += 0.2;
    } else {
      const double q3s = std::atan2(-0.4331, 0.0203) + M_PI;
      qa(2) = q3s - 0.5; qb(2) = q3s; back = true;
    }
    for (auto strat : {SingularityStrategy::Consistent, SingularityStrategy::Naive, SingularityStrategy::DampedLeastSquares, SingularityStrategy::Truncation}) {
      SingularityControlOptions opt;
      opt.strategy = strat;
      opt.factor = factor;
      opt.eta = 0.05;
      opt.kd_posture = 5;
      if (std::string(factor) == "elbow") opt.rate_sign = 1;
      const CrossingRun r = crossing("puma560", pointOn("link6", Eigen::Vector3d(0, 0, 0.1)), qa, qb, back, opt, 1.5, 3.0, std::string(factor) == "wrist");
      std::cout << factor << " " << toString(strat) << " completed " << r.completed << " " << r.message << " peak tau " << r.peak_tau
                << " step " << r.peak_step << " trans " << r.transition_step << " perp " << r.peak_perp << " min|s| " << r.min_abs_s
                << " final s " << r.final_s << " events " << r.events.size() << "\n";
    }
  }
}

}  // namespace
}  // namespace opspace::test
namespace opspace::test {
namespace {
TEST(SingularityControl, Explore2) {
  const auto robot = findShippedRobot("puma560");
  const double q3s = std::atan2(-0.4331, 0.0203) + M_PI;
  Eigen::VectorXd qa = robot.nominal_q, qb = robot.nominal_q;
  qa(2) = q3s - 0.5; qb(2) = q3s;
  for (int sign : {0, -1, 1}) {
    SingularityControlOptions opt;
    opt.factor = "elbow";
    opt.rate_sign = sign;
    const CrossingRun r = crossing("puma560", pointOn("link6", Eigen::Vector3d(0, 0, 0.1)), qa, qb, true, opt, 1.5, 3.5);
    std::cout << "elbow sign " << sign << " completed " << r.completed << " peak tau " << r.peak_tau << " step " << r.peak_step << " trans " << r.transition_step
              << " perp " << r.peak_perp << " min|s| " << r.min_abs_s << " final s " << r.final_s << " events " << r.events.size() << " q_end " << r.q_end.transpose() << "\n";
  }
  const auto panda = findShippedRobot("panda");
  Eigen::VectorXd pa = panda.nominal_q, pb = panda.nominal_q;
  const double q4s = std::atan2(-0.0825 * 0.7, 0.316 * 0.384 - 0.0825 * 0.0825);
  pa(3) = q4s - 0.6; pb(3) = q4s;
  for (auto strat : {SingularityStrategy::Consistent, SingularityStrategy::Naive, SingularityStrategy::DampedLeastSquares, SingularityStrategy::Truncation}) {
    SingularityControlOptions opt;
    opt.factor = "elbow";
    opt.strategy = strat;
    opt.eta = 0.01;
    opt.kp_posture = 25;
    opt.kd_posture = 10;
    const CrossingRun r = crossing("panda", pointOn("panda_link5", Eigen::Vector3d::Zero(), TaskSelection::position()), pa, pb, true, opt, 1.5, 3.5);
    std::cout << "panda " << toString(strat) << " completed " << r.completed << " peak tau " << r.peak_tau << " step " << r.peak_step << " trans " << r.transition_step
              << " perp " << r.peak_perp << " min|s| " << r.min_abs_s << " final s " << r.final_s << " events " << r.events.size() << " q_end " << r.q_end.transpose() << "\n";
  }
}
}  // namespace
}  // namespace opspace::test
