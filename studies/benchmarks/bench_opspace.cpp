// bench_opspace: the full operational-space model update (item 4 of issue #2) for the 7-DOF
// Panda (6-D task) and the PUMA 560, next to baselines measured in the same run:
//  * Simbody's own realize(Velocity) of the state (unavoidable part of any update),
//  * Simbody's full forward dynamics (realize(Acceleration)),
// so the figures can be quoted as ratios on this shared, noisy machine.

#include <benchmark/benchmark.h>

#include <Simbody.h>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/control/operational_space_controller.hpp>
#include <opspace/dynamics/task_jacobian.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <opspace/systems/shipped_robots.hpp>

namespace {

struct Fixture {
  explicit Fixture(const std::string& name) : model(load(name)) {
    const opspace::ShippedRobot r = opspace::findShippedRobot(name);
    q = r.nominal_q;
    point.link = r.tip;
    point.p_L = r.point;
    qdot = Eigen::VectorXd::Constant(model.nv(), 0.3);
    state = model.defaultState();
    model.setState(state, q, qdot);
  }
  static opspace::RobotModel load(const std::string& name) {
    return opspace::RobotModel::fromUrdfFile(opspace::systemsDirectory() + "/models/" + name + ".urdf");
  }
  opspace::RobotModel model;
  Eigen::VectorXd q, qdot;
  opspace::OperationalPoint point;
  SimTK::State state;
};

void touchQ(Fixture& f, benchmark::State& st) {
  // Invalidate the cached kinematics as a new sample would, without changing the numbers.
  f.state.updQ()[0] = f.q(0) + 1e-12 * static_cast<double>(st.iterations() & 1);
}

void BM_OpspaceModel(benchmark::State& st, const std::string& robot) {
  Fixture f(robot);
  opspace::OperationalSpaceModel osm;
  for (auto _ : st) {
    touchQ(f, st);
    f.model.system().realize(f.state, SimTK::Stage::Velocity);
    opspace::computeOperationalSpaceModel(f.model, f.state, f.point, {}, osm);
    benchmark::DoNotOptimize(osm.Lambda);
  }
}

void BM_RealizeVelocity(benchmark::State& st, const std::string& robot) {
  Fixture f(robot);
  for (auto _ : st) {
    touchQ(f, st);
    f.model.system().realize(f.state, SimTK::Stage::Velocity);
    benchmark::DoNotOptimize(f.state.getU());
  }
}

void BM_ForwardDynamics(benchmark::State& st, const std::string& robot) {
  Fixture f(robot);
  for (auto _ : st) {
    touchQ(f, st);
    f.model.system().realize(f.state, SimTK::Stage::Acceleration);
    benchmark::DoNotOptimize(f.state.getUDot());
  }
}

// The two-rate scheme of paper section 4 (toolkit/sim/controller.hpp): the slow layer is the
// full model update above; the fast servo layer only needs the current kinematics (x, J, via
// realize(Velocity) and the task Jacobian) and the latest Lambda, mu, p:
//   F = Lambda F* + mu + p,  F* = -kp (x - x_d) - kv xdot,  Gamma = J^T F.
void BM_FastServoLayer(benchmark::State& st, const std::string& robot) {
  Fixture f(robot);
  opspace::OperationalSpaceModel osm;
  opspace::computeOperationalSpaceModel(f.model, f.state, f.point, {}, osm);  // the slow layer, once
  const Eigen::MatrixXd Lambda = *osm.Lambda;
  const Eigen::VectorXd mu = *osm.mu, p = *osm.p;
  const Eigen::Vector3d x_d = osm.task.p_BP + Eigen::Vector3d(0.01, 0, 0);
  opspace::TaskKinematics tk;
  Eigen::VectorXd tau;
  for (auto _ : st) {
    touchQ(f, st);
    f.model.system().realize(f.state, SimTK::Stage::Velocity);
    opspace::computeTaskKinematics(f.model, f.state, f.point, tk);
    const Eigen::VectorXd xdot = tk.J * f.qdot;
    Eigen::VectorXd Fstar = -10.0 * xdot;
    Fstar.head<3>() += -100.0 * (tk.p_BP - x_d);
    tau = tk.J.transpose() * (Lambda * Fstar + mu + p);
    benchmark::DoNotOptimize(tau);
  }
}

// The controller class itself (toolkit/control/operational_space_controller), for the 7-DOF arm
// with a posture task in the null space:
//   servo_cached    the two-rate servo tick between parameter updates (parameters at 100 Hz): mu
//                   from the held velocity coefficients Pi and the tick's qdot;
//   full_<route>    a single-rate tick (parameters at every servo tick), the slow layer on the
//                   kernel (the default) or on the Simbody route;
//   slow_<route>    the two-rate slow layer alone: Lambda, p, N^T and the coefficients Pi of
//                   mu = Pi [qdot qdot] (the kernel's velocity passes, or n(n+1)/2 evaluations of mu
//                   by polarization on the Simbody route). It runs at the parameter rate.
enum class ControllerBench { ServoCached, Full, Slow };
void BM_ControllerStep(benchmark::State& st, ControllerBench what, opspace::ModelRoute route) {
  Fixture f("panda");
  opspace::OperationalSpaceGains gains;
  gains.kp_posture = 10;
  gains.kd_posture = 2;
  opspace::OperationalSpaceModel osm;
  opspace::computeOperationalSpaceModel(f.model, f.state, f.point, {}, osm);
  opspace::OperationalSpaceController ctrl(f.point, opspace::holdTrajectory(osm.task.p_BP, osm.task.R_BL), gains);
  ctrl.setRates(1e-3, what == ControllerBench::Full ? 0.0 : 1e-2);
  ctrl.setModelRoute(route);
  Eigen::VectorXd tau;
  opspace::ControllerContext ctx{f.model, 0.0, f.q, f.qdot, Eigen::VectorXd()};
  ctrl.updateParameters(ctx);
  for (auto _ : st) {
    touchQ(f, st);
    f.model.system().realize(f.state, SimTK::Stage::Velocity);
    if (what == ControllerBench::Slow) {
      ctrl.updateParameters(ctx);
      benchmark::ClobberMemory();
    } else {
      ctrl.servo(ctx, tau);  // single rate: the servo runs the slow layer itself
      benchmark::DoNotOptimize(tau);
    }
  }
}

BENCHMARK_CAPTURE(BM_ControllerStep, panda_servo_cached, ControllerBench::ServoCached, opspace::ModelRoute::Kernel);
BENCHMARK_CAPTURE(BM_ControllerStep, panda_full_kernel, ControllerBench::Full, opspace::ModelRoute::Kernel);
BENCHMARK_CAPTURE(BM_ControllerStep, panda_full_simbody, ControllerBench::Full, opspace::ModelRoute::Simbody);
BENCHMARK_CAPTURE(BM_ControllerStep, panda_slow_kernel, ControllerBench::Slow, opspace::ModelRoute::Kernel);
BENCHMARK_CAPTURE(BM_ControllerStep, panda_slow_simbody, ControllerBench::Slow, opspace::ModelRoute::Simbody);
BENCHMARK_CAPTURE(BM_RealizeVelocity, panda, std::string("panda"));
BENCHMARK_CAPTURE(BM_FastServoLayer, panda, std::string("panda"));
BENCHMARK_CAPTURE(BM_ForwardDynamics, panda, std::string("panda"));
BENCHMARK_CAPTURE(BM_OpspaceModel, panda, std::string("panda"));
BENCHMARK_CAPTURE(BM_RealizeVelocity, puma560, std::string("puma560"));
BENCHMARK_CAPTURE(BM_FastServoLayer, puma560, std::string("puma560"));
BENCHMARK_CAPTURE(BM_ForwardDynamics, puma560, std::string("puma560"));
BENCHMARK_CAPTURE(BM_OpspaceModel, puma560, std::string("puma560"));

}  // namespace

BENCHMARK_MAIN();
