// `opspace simulate SCENARIO.toml`: runs a scenario (docs/simulation.md) and writes
// trajectory.csv and manifest.json to notebooks-data/<scenario>/<run-id>/ (or --out). The
// assembly and the run are the library's (opspace/studies/scenario_simulation.hpp); this file
// parses the options and prints.
// Exit codes: 0 complete, 1 the integrator failed (the partial trajectory is kept and the
// manifest says "complete": false), 2 bad input (nothing is written).

#include <iomanip>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "inspect_command.hpp"
#include <opspace/studies/scenario_simulation.hpp>

namespace opspace::studies::cli {
namespace {

struct SimulateArgs {
  std::string scenario;
  std::vector<std::string> systems_files;
  ScenarioOverrides overrides;
  ScenarioRunOptions run;
};

int runSimulate(const SimulateArgs& a) {
  Scenario sc = loadScenario(a.scenario, SystemRegistry::withFiles(a.systems_files));
  applyOverrides(sc, a.overrides);
  ScenarioSimulation simulation(std::move(sc));
  for (const auto& w : simulation.model().warnings()) std::cerr << "opspace: warning: " << w.message() << "\n";
  const ScenarioRunResult run = simulation.run(a.run);
  const SimulationResult& result = run.simulation;
  std::cout << "wrote " << (run.folder / "trajectory.csv").string() << " (" << run.rows << " rows) and "
            << "manifest.json; " << toString(simulation.scenario().integrator.kind) << ": " << result.stats.rhs_evaluations
            << " right-hand-side evaluations, " << result.stats.steps << " steps, " << std::setprecision(3)
            << result.wall_seconds << " s wall\n";
  if (!result.completed) {
    std::cerr << "opspace: error: " << result.message << " (partial trajectory kept, manifest says complete: false)\n";
    return 1;
  }
  return 0;
}

}  // namespace

std::function<int()> addSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  ScenarioOverrides& o = args->overrides;
  CLI::App* sub = app.add_subcommand("simulate", "Run a scenario file (robot, controller, environment, integrator)");
  sub->add_option("scenario", args->scenario, "Scenario TOML file")->required();
  addSystemsOption(*sub, args->systems_files);
  sub->add_option("--out", args->run.out, "Run folder to create (default notebooks-data/<scenario>/<run-id>)");
  // Each override is unset unless given (ScenarioOverrides: std::optional fields).
  auto text = [&](const char* flag, std::optional<std::string>& field, const char* help) {
    sub->add_option_function<std::string>(flag, [&field](const std::string& v) { field = v; }, help);
  };
  auto number = [&](const char* flag, std::optional<double>& field, const char* help) {
    sub->add_option_function<double>(flag, [&field](const double& v) { field = v; }, help);
  };
  text("--integrator", o.integrator,
       "Override the scenario's integrator: cvode-adams | cvode-bdf | arkode-erk | ida | simbody-rkm");
  text("--null-space", o.null_space,
       "Override an operational-space controller's null-space inverse: dynamically-consistent | "
       "pseudo-inverse | damped-least-squares[:rho] | dynamically-consistent:<inverse> | kinematic:<inverse> "
       "(inverse: exact | truncate[:t] | damp[:rho])");
  number("--duration", o.duration, "Override the scenario's duration (s)");
  number("--k-dextrous", o.k_dextrous, "Override a dextrous controller's k_d (eq. 30; 0: no coordination)");
  number("--k-limit", o.k_limit, "Override a dextrous controller's joint-limit potential gain");
  text("--strategy", o.strategy,
       "Override a singularity controller's strategy: consistent (paper section 5.3) | naive | dls | truncation");
  text("--decoupling", o.decoupling,
       "Override an operational-space controller's decoupling: full (Lambda^, mu^) | none "
       "(the comparison controller: constant Lambda^, no mu^)");
  number("--parameter-rate", o.parameter_rate,
         "Override the controller's parameter update rate (Hz; 0: single rate, the parameters at every servo tick)");
  text("--velocity-terms", o.velocity_terms,
       "Override an operational-space controller's two-rate velocity terms: factored (mu = Pi [qdot qdot], Pi at the "
       "parameter rate, qdot at the servo rate; paper section 4) | held (mu at the parameter rate)");
  number("--estimate-mass-scale", o.estimate_mass_scale,
         "Override an operational-space or augmented-object controller's model error: every mass and inertia of "
         "its estimate scaled by this");
  number("--tension-ki", o.tension_ki,
         "Override an augmented-object controller's integral gain on the transmitted tension (1/s; 0: feed-forward only)");
  text("--split", o.split, "Override an augmented-object controller's force split: minimum-effort | equal");
  sub->add_option("--run-id", args->run.run_id, "Name of the run folder (default: UTC time and integrator)");
  sub->add_flag("--quiet", args->run.quiet, "No progress on stderr");
  sub->add_option("--max-servo-ticks", args->run.max_servo_ticks, "Refuse a run of more servo ticks (duration x servo rate)")
      ->capture_default_str();
  sub->add_option("--max-output-rows", args->run.max_output_rows, "Refuse a run whose trajectory.csv would have more rows")
      ->capture_default_str();
  sub->add_option("--max-output-bytes", args->run.max_output_bytes,
                  "Refuse a run whose trajectory.csv would be larger (rows x columns x 24 B)")
      ->capture_default_str();
  return [sub, args]() { return sub->parsed() ? runSimulate(*args) : -1; };
}

}  // namespace opspace::studies::cli
