#pragma once
// Assembling and running a scenario (scenario.hpp): the library behind `opspace simulate`,
// shared by the command line, the examples and the Python bindings.
//
//   Scenario sc = loadScenario("studies/scenarios/puma_circle.toml");
//   ScenarioOverrides o;
//   o.integrator = "ida";                               // optional: what --integrator does
//   applyOverrides(sc, o);
//   ScenarioSimulation sim(sc);                         // system, controller, sensor, simulation
//   ScenarioRunOptions run_options;
//   run_options.out = "runs/circle";
//   ScenarioRunResult run = sim.run(run_options);
//   // run.folder/trajectory.csv, run.folder/manifest.json; run.simulation.completed
//
// The assembly builds the system (a URDF arm, a dual-arm closed chain, a shipped macro/mini or
// multi-arm system, with contact when the scenario has an [environment]), places the initial
// configuration (Simbody's Assembler for multi-arm systems, inverse kinematics for a
// singularity line given by through_q), builds the controller with its trajectory and its
// estimate model, and the force sensor. Every problem in the scenario is a BadInput naming the
// file, the line and the key; nothing is written until the input has been accepted.

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <opspace/control/controller.hpp>
#include <opspace/model/robot_model.hpp>
#include <opspace/sim/contact.hpp>
#include <opspace/sim/simulation.hpp>
#include <opspace/studies/scenario.hpp>

namespace opspace::studies {

/// What `opspace simulate`'s override options change in a loaded scenario; each unset field
/// leaves the file's value. Errors name the override as the command line spells it
/// ("--null-space: the scenario's controller is not operational-space").
struct ScenarioOverrides {
  std::optional<std::string> integrator;   ///< cvode-adams | cvode-bdf | arkode-erk | ida | simbody-rkm
  std::optional<double> duration;          ///< s, > 0
  std::optional<double> estimate_mass_scale;  ///< operational-space or augmented-object estimate, > 0
  std::optional<double> tension_ki;        ///< augmented-object, >= 0
  std::optional<std::string> split;        ///< augmented-object: minimum-effort | equal
  std::optional<std::string> decoupling;   ///< operational-space: full | none
  std::optional<std::string> velocity_terms;  ///< operational-space, two-rate: factored | held
  std::optional<double> parameter_rate;    ///< operational-space, joint-pd: Hz, >= 0 (0: single rate)
  std::optional<double> k_dextrous, k_limit;  ///< dextrous, >= 0
  std::optional<std::string> strategy;     ///< singularity: consistent | naive | dls | truncation
  std::optional<std::string> null_space;   ///< operational-space (NullSpaceInverse::parse)
};

/// Applies `o` to `sc`; throws BadInput for a bad value or an override the scenario's
/// controller does not have.
void applyOverrides(Scenario& sc, const ScenarioOverrides& o);

struct ScenarioRunOptions {
  std::filesystem::path out;  ///< the run folder; empty: notebooks-data/<scenario>/<run-id>
  std::string run_id;         ///< empty: UTC time, integrator and the controller's variant
  bool quiet = false;         ///< no progress display on stderr
  /// Work bounds, checked before anything is written (docs/reliability.md "Bounds"): servo
  /// ticks (duration x the faster of servo_rate and parameter_rate, with a controller),
  /// trajectory rows (duration x output_rate) and trajectory.csv's estimated size (rows x
  /// columns x 24 bytes). Beyond any, the run is bad input naming the figure and the flag.
  double max_servo_ticks = 1e8;      ///< --max-servo-ticks
  double max_output_rows = 1e7;      ///< --max-output-rows
  double max_output_bytes = 4e9;     ///< --max-output-bytes
};

struct ScenarioRunResult {
  std::filesystem::path folder;  ///< holds trajectory.csv and manifest.json
  SimulationResult simulation;   ///< completed == false: the integrator failed; the partial trajectory is kept
  long rows = 0;                 ///< trajectory.csv's data rows
};

/// A scenario's system, controller, sensor and simulation, ready to run.
class ScenarioSimulation {
 public:
  /// Throws BadInput naming the scenario's file, line and key.
  explicit ScenarioSimulation(Scenario scenario);
  ~ScenarioSimulation();
  ScenarioSimulation(const ScenarioSimulation&) = delete;
  ScenarioSimulation& operator=(const ScenarioSimulation&) = delete;

  const Scenario& scenario() const { return sc_; }
  /// The simulated system (with its contact extension, when there is an [environment]).
  const RobotModel& model() const { return *model_; }
  /// "puma560", "dual-arm(...)", "macro-mini(...)", "multi-arm(...)".
  const std::string& label() const { return label_; }
  const Eigen::VectorXd& q0() const { return q0_; }
  const Eigen::VectorXd& qdot0() const { return qdot0_; }
  /// Null for [controller] type = "none" without a sensor.
  const std::shared_ptr<Controller>& controller() const { return controller_; }
  /// The simulation, for a caller that records or steers it itself instead of run().
  Simulation& simulation() { return *sim_; }
  /// Replaces the controller before run(), e.g. with one that wraps controller() (the paper
  /// claims' mutation tests build wrong implementations this way). It ticks at the scenario's
  /// servo and parameter rates; a grasp-wrench sensor keeps reading for the original
  /// augmented-object controller. Throws BadInput after run() or for a null controller.
  void setController(std::shared_ptr<Controller> controller);

  /// Runs the scenario once and writes trajectory.csv and manifest.json to a new run folder
  /// (staged, then renamed: a failed run leaves no folder except when the integrator fails
  /// part-way, which keeps the partial trajectory and says "complete": false). Throws
  /// BadInput when the folder exists.
  ScenarioRunResult run(const ScenarioRunOptions& options = {});

 private:
  /// ScenarioRunOptions' work bounds against this scenario; throws UsageError (bad input).
  void checkRunBounds(const ScenarioRunOptions& o) const;
  Scenario sc_;
  std::string urdf_xml_, label_;
  std::shared_ptr<ContactModel> contact_;
  std::unique_ptr<RobotModel> model_;
  Eigen::VectorXd q0_, qdot0_;
  std::shared_ptr<Controller> controller_;
  std::shared_ptr<const AugmentedObjectController> grasp_sensor_;
  std::shared_ptr<ForceSensor> sensor_;
  std::unique_ptr<Simulation> sim_;
  bool ran_ = false;
};

}  // namespace opspace::studies
