#pragma once
// A simulation: a RobotModel's Simbody system, an initial state, a sampled controller, an
// integrator and the samples taken at a fixed output rate.
//
// The run visits, in time order, every event: controller ticks (servo and parameter layers,
// at exact multiples k * period), output times (k * output_period) and the end. The
// integrator is stopped at each event; after a servo tick the new torques are written to the
// state and the integrator is reinitialized there (multistep methods restart). Event times
// closer than 1e-12 s (relative to t) are one event. On an integration failure the samples
// taken so far are kept and the result is marked incomplete.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>

#include <opspace/model/robot_model.hpp>
#include <opspace/control/controller.hpp>
#include <opspace/sim/integrator.hpp>

namespace opspace {

class AugmentedObjectController;

struct SimulationOptions {
  double duration = 1.0;
  double output_period = 0.01;  ///< 0: no samples except at t = 0 and at the end
  IntegratorOptions integrator;
  /// Assemble the initial state (Simbody's Assembler) when its position or velocity
  /// constraint error exceeds this, e.g. for closed chains started from a rough guess.
  double assembly_accuracy = 1e-12;
  /// Clamp each joint's commanded torque to +-its URDF effort limit (joints with a finite,
  /// positive effort) before it is applied, as a real drive does; SimulationResult::limits
  /// records when. Off: the commanded torque is applied as it is (and still recorded there).
  bool effort_limits = false;
};

/// One interval during which a joint's torque was clamped ("effort") or its coordinate was past
/// a position limit ("limit"), as seen at the servo ticks.
struct LimitEvent {
  std::string kind;    ///< "effort" | "limit"
  std::string joint;   ///< the coordinate's name
  double t_start = 0, t_end = 0;
  double peak = 0;     ///< effort: max |commanded| / limit; limit: max distance past it (rad or m)
};

/// What the run asked of the joints beyond their limits (SimulationOptions::effort_limits,
/// ModelOptions::joint_stops).
struct LimitReport {
  long saturated_ticks = 0;     ///< servo ticks with some commanded torque beyond its effort
  long past_limit_ticks = 0;    ///< servo ticks with some coordinate past a position limit
  double peak_effort_ratio = 0; ///< max |commanded torque| / effort over ticks and joints
  double peak_past_limit = 0;   ///< max distance past a position limit at a tick
  std::vector<LimitEvent> events;  ///< in start order; at most 1000 kept
  long events_dropped = 0;
};

/// What a recorder sees at an output time.
struct Sample {
  double t;
  const SimTK::State& state;       ///< realized to Stage::Acceleration
  const Eigen::VectorXd& tau;      ///< the torques held at t (after a tick at t)
  const Eigen::VectorXd& wrench;   ///< the sensor reading (empty if no sensor)
};

struct SimulationResult {
  bool completed = false;
  std::string message;             ///< the failure, when not completed
  double t_end = 0;
  IntegratorStats stats;
  long servo_ticks = 0, parameter_ticks = 0, samples = 0;
  double wall_seconds = 0;
  LimitReport limits;
};

/// A controller returned a non-finite or wrong-size torque, or threw opspace::Singular. Thrown
/// at t = 0; later it ends the run with SimulationResult::completed = false and the message.
class ControllerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Simulation {
 public:
  /// `q0`, `qdot0`: independent coordinates and speeds (RobotModel::setState).
  Simulation(const RobotModel& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& qdot0,
             const SimulationOptions& options);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  void setController(std::shared_ptr<Controller> controller) { controller_ = std::move(controller); }
  /// Called at every output time (and at t = 0 and at the end).
  void setRecorder(std::function<void(const Sample&)> recorder) { recorder_ = std::move(recorder); }
  /// Called with the simulated time after each output sample (for a progress display).
  void setProgress(std::function<void(double t, double duration)> progress) { progress_ = std::move(progress); }
  /// Called at every servo tick before the controller, to let a sensor take its reading.
  void setSensor(std::function<Eigen::VectorXd(const SimTK::State&)> sensor) { sensor_ = std::move(sensor); }

  const SimTK::State& initialState() const;
  SimulationResult run();

 private:
  const RobotModel& model_;
  SimulationOptions options_;
  std::unique_ptr<SimTK::State> initial_;
  std::shared_ptr<Controller> controller_;
  std::function<void(const Sample&)> recorder_;
  std::function<void(double, double)> progress_;
  std::function<Eigen::VectorXd(const SimTK::State&)> sensor_;
};

/// max |position constraint error| and max |velocity constraint error| of a state realized to
/// Velocity (0 for a system without constraints).
double positionConstraintError(const SimTK::State& state);
double velocityConstraintError(const SimTK::State& state);

/// The sensor an AugmentedObjectController needs in simulation (Simulation::setSensor): at each
/// servo tick, the grasp wrenches the arms apply to the object under the held torques, stacked
/// (what wrist F/T sensors or joint-torque sensing give a real robot). `model` must outlive it.
std::function<Eigen::VectorXd(const SimTK::State&)> graspWrenchSensor(std::shared_ptr<const AugmentedObjectController> controller,
                                                                       const RobotModel& model);

}  // namespace opspace
