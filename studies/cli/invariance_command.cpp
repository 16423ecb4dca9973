// `opspace invariance`: the representation-invariance check (analysis/representation_invariance)
// over a seeded sweep of configurations, for every orientation representation.

#include <Simbody.h>

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "inspect_command.hpp"
#include <opspace/io/detail/json_eigen.hpp>
#include <opspace/io/progress.hpp>
#include <opspace/dynamics/task_coordinates.hpp>
#include <opspace/analysis/representation_invariance.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies::cli {
namespace {

struct InvarianceArgs {
  RobotArgs robot;
  PointArgs point;
  int samples = 50;
  long long seed = 20261213;
  bool json = false;
};

int runInvariance(const InvarianceArgs& a) {
  if (a.samples < 1 || a.samples > 1000000) throw UsageError("--samples must be in [1, 1000000], got " + std::to_string(a.samples));
  if (a.seed < 0 || a.seed > 4294967295LL) throw UsageError("--seed must be in [0, 4294967295], got " + std::to_string(a.seed));
  std::string path;
  const RobotModel model = loadRobot(a.robot, path);
  const OperationalPoint point = parsePoint(model, path, a.point);
  if (rotationBlock(point.task) < 0)
    throw UsageError("invariance needs a task with the rotation rows wx,wy,wz in order (full or orientation); "
                     "--task is " + point.task.describe());

  InvarianceSweepOptions options;
  options.random_samples = a.samples;
  options.seed = static_cast<unsigned>(a.seed);
  std::optional<ProgressDisplay> progress;
  options.progress = [&](int done, int total) {
    if (!progress) progress.emplace("invariance " + model.name(), "configurations", total, a.samples < 1000);
    progress->update(done);
    if (done == total) progress->finish(done);
  };
  const InvarianceSweep sweep = sweepRepresentationInvariance(model, point, options);

  if (a.json) {
    nlohmann::json j;
    j["robot"] = model.name();
    j["urdf"] = path;
    j["tip"] = point.link;
    j["point"] = toJson(Eigen::VectorXd(point.p_L));
    j["task"] = point.task.describe();
    j["seed"] = sweep.seed;
    j["configurations"] = sweep.samples;
    j["passed"] = sweep.passed();
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& row : sweep.rows) {
      nlohmann::json o;
      o["representation"] = row.representation;
      o["evaluated"] = row.evaluated;
      o["representation_singular"] = row.representation_singular;
      o["dynamics_singular"] = row.dynamics_singular;
      o["failed"] = row.failed;
      for (size_t i = 0; i < row.worst_ratio.size(); ++i)
        o["checks"][row.worst_ratio[i].first] = {{"worst_residual", toJson(row.worst_residual[i].second)},
                                                 {"worst_residual_over_tolerance", toJson(row.worst_ratio[i].second)}};
      rows.push_back(o);
    }
    j["representations"] = rows;
    std::cout << std::setprecision(17) << j.dump(2) << "\n";
    return sweep.passed() ? 0 : 1;
  }
  std::ostream& os = std::cout;
  os << "representation invariance (paper section 3.2) for " << model.name() << " (" << path << ")\n"
     << "operational point: link '" << point.link << "', p_L = [" << point.p_L.transpose() << "], task "
     << point.task.describe() << "\n"
     << "configurations: " << sweep.samples << " (" << a.samples << " random, seed " << sweep.seed
     << "; every joint at its lower and at its upper limit; 3 task frames at representation singularities)\n"
     << "each cell: worst residual / its round-off tolerance (<= 1 passes)\n\n";
  os << std::left << std::setw(12) << "repr." << std::right << std::setw(6) << "ok" << std::setw(9) << "r-sing"
     << std::setw(9) << "d-sing" << std::setw(8) << "failed";
  const std::vector<std::string> checks = {"eq7_vs_direct", "back_to_basic", "kinetic_energy",
                                           "mu_vs_direct", "p_vs_direct", "force_round_trip"};
  for (const auto& c : checks) os << std::setw(18) << c;
  os << "\n" << std::setprecision(3);
  for (const auto& row : sweep.rows) {
    os << std::left << std::setw(12) << row.representation << std::right << std::setw(6)
       << row.evaluated - row.representation_singular - row.dynamics_singular << std::setw(9)
       << row.representation_singular << std::setw(9) << row.dynamics_singular << std::setw(8) << row.failed;
    for (const auto& c : checks) {
      double v = 0;
      for (const auto& [name, ratio] : row.worst_ratio)
        if (name == c) v = ratio;
      os << std::setw(18) << v;
    }
    os << "\n";
  }
  os << "\nr-sing: at a representation singularity (reported, not a failure); d-sing: the basic model is\n"
        "singular there (a kinematic singularity).\n"
     << "result: " << (sweep.passed() ? "PASSED" : "FAILED") << "\n";
  return sweep.passed() ? 0 : 1;
}

}  // namespace

std::function<int()> addInvarianceCommand(CLI::App& app) {
  auto args = std::make_shared<InvarianceArgs>();
  CLI::App* sub = app.add_subcommand("invariance", "Representation-invariance check over a seeded sweep");
  sub->add_option("robot", args->robot.robot, "Shipped robot name, a --systems robot's name, or URDF path")->required();
  addSystemsOption(*sub, args->robot.systems_files);
  sub->add_option("--tip", args->point.tip, "Link carrying the operational point")->required();
  sub->add_option("--point", args->point.point, "Point in the tip link frame: x,y,z (m)");
  sub->add_option("--task", args->point.task, "full | orientation (the rotation rows are needed)");
  sub->add_option("--gravity", args->robot.gravity, "Gravity gx,gy,gz in the base frame (m/s^2)");
  sub->add_option("--fixed-joints", args->robot.fixed, "merge | weld");
  sub->add_option("--samples", args->samples, "Random configurations (default 50)");
  sub->add_option("--seed", args->seed, "Seed of the sweep (default 20261213)");
  sub->add_flag("--json", args->json, "Print JSON");
  return [sub, args]() { return sub->parsed() ? runInvariance(*args) : -1; };
}

}  // namespace opspace::studies::cli
