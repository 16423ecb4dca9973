// bench_simulation: right-hand-side evaluations and wall time per simulated second, for every
// integrator at two tolerances, on the 7-DOF Panda (free motion under gravity) and on the
// dual-arm closed chain (two Pandas welded to a box, falling under gravity, with projection
// where the integrator offers it). Wall times are also given as a ratio to simbody-rkm at
// the same tolerance on the same system, measured in the same run (this machine is shared and
// noisy: quote the ratios). A documented harness, not Google Benchmark: each cell is one
// whole simulation, repeated --repeat times (default 3) and the median kept.
//
//   bench_simulation [--duration-arm S] [--duration-chain S] [--repeat N]

#include <Simbody.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <map>
#include <vector>

#include <opspace/systems/dual_arm.hpp>
#include <opspace/model/robot_model.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/sim/simulation.hpp>

namespace {

using opspace::IntegratorKind;

struct Cell {
  double rhs_per_s = 0, wall_per_s = 0;
  bool ok = true;
};

Cell measure(const opspace::RobotModel& model, const Eigen::VectorXd& q0, IntegratorKind kind, double rtol,
             double duration, int repeat) {
  std::vector<double> walls;
  Cell c;
  for (int r = 0; r < repeat; ++r) {
    opspace::SimulationOptions o;
    o.duration = duration;
    o.output_period = 0.0;
    o.integrator.kind = kind;
    o.integrator.rtol = rtol;
    o.integrator.atol = rtol * 1e-2;
    o.integrator.projection_accuracy = std::min(1e-10, rtol * 1e-2);
    opspace::Simulation sim(model, q0, Eigen::VectorXd::Constant(model.nv(), 0.2), o);
    const auto res = sim.run();
    c.ok = c.ok && res.completed;
    c.rhs_per_s = static_cast<double>(res.stats.rhs_evaluations) / duration;
    walls.push_back(res.wall_seconds / duration);
  }
  std::sort(walls.begin(), walls.end());
  c.wall_per_s = walls[walls.size() / 2];
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  double d_arm = 1.0, d_chain = 0.5;
  int repeat = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--duration-arm")) d_arm = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--duration-chain")) d_chain = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeat")) repeat = std::atoi(argv[i + 1]);
    else {
      std::cerr << "usage: bench_simulation [--duration-arm S] [--duration-chain S] [--repeat N]\n";
      return 2;
    }
  }
  if (!(d_arm > 0) || !(d_chain > 0) || repeat < 1) {
    std::cerr << "bench_simulation: durations must be positive and --repeat >= 1\n";
    return 2;
  }
  const opspace::ShippedRobot panda = opspace::findShippedRobot("panda");
  const opspace::RobotModel arm = opspace::RobotModel::fromUrdfFile(panda.urdf_path);
  opspace::DualArmSpec spec;
  spec.arm_urdf = panda.urdf_path;
  spec.tip_link = "panda_link8";
  spec.q_arm = panda.nominal_q;
  const opspace::DualArmSystem dual = opspace::makeDualArm(spec);
  const opspace::RobotModel chain = opspace::RobotModel::fromUrdfString(dual.urdf_xml, "dual panda", dual.options);

  const std::vector<IntegratorKind> kinds = {IntegratorKind::SimbodyRkm, IntegratorKind::CvodeAdams,
                                             IntegratorKind::CvodeBdf, IntegratorKind::ArkodeErk, IntegratorKind::Ida};
  std::cout << "| system | integrator | projection | rtol | RHS evaluations / simulated s | wall ms / simulated s | wall ratio to simbody-rkm |\n"
            << "|---|---|---|---|---|---|---|\n";
  struct Sys {
    const char* name;
    const opspace::RobotModel& model;
    Eigen::VectorXd q0;
    double duration;
  };
  for (const Sys& sys : {Sys{"Panda (7 DOF)", arm, panda.nominal_q, d_arm}, Sys{"dual-arm chain (20 DOF, 12 constraints)", chain, dual.q0, d_chain}}) {
    for (double rtol : {1e-6, 1e-9}) {
      double baseline = 0;
      for (IntegratorKind k : kinds) {
        const Cell c = measure(sys.model, sys.q0, k, rtol, sys.duration, repeat);
        if (k == IntegratorKind::SimbodyRkm) baseline = c.wall_per_s;
        const bool projects = k == IntegratorKind::SimbodyRkm || k == IntegratorKind::CvodeBdf || k == IntegratorKind::ArkodeErk;
        std::cout << "| " << sys.name << " | " << opspace::toString(k) << " | " << (projects ? "yes" : "no") << " | "
                  << rtol << " | " << std::fixed
                  << std::setprecision(0) << c.rhs_per_s << " | " << std::setprecision(1) << 1e3 * c.wall_per_s
                  << " | " << std::setprecision(2) << c.wall_per_s / baseline << (c.ok ? "" : " (FAILED)") << " |\n";
        std::cout.unsetf(std::ios::fixed);
      }
    }
  }
  return 0;
}
