#pragma once
// Scenario files (TOML): a robot or composed system, a controller, an environment, an
// integrator and a run. The format is in docs/simulation.md; the shipped examples are in
// studies/scenarios/. loadScenario only reads and validates the file; scenario_simulation.hpp
// assembles and runs what it describes (the library behind `opspace simulate`). Every error
// names the file, the line and the key:
//   "studies/scenarios/puma_pd.toml:14: [controller] kp: expected 6 numbers, got 5"

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opspace/control/operational_space_controller.hpp>
#include <opspace/control/singularity_control.hpp>
#include <opspace/control/dextrous_coordination.hpp>
#include <opspace/control/augmented_object_controller.hpp>
#include <opspace/systems/dual_arm.hpp>
#include <opspace/systems/system_registry.hpp>
#include <opspace/model/inertial_edit.hpp>
#include <opspace/dynamics/operational_point.hpp>
#include <opspace/sim/contact.hpp>
#include <opspace/sim/integrator.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies {

/// [controller.trajectory] type = "circle": a circle of radius r about `axis`, period T, starting
/// along start_direction from the circle's centre; the orientation rocks by `amplitude` about
/// the axis (circleTrajectory). `ramp` (s, >= 0): the circle starts at rest and reaches its
/// speed over the first `ramp` seconds (minimum-jerk rate profile); 0: a velocity step at t = 0.
struct CircleSpec {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ(), start_direction = Eigen::Vector3d::UnitX();
  double radius = 0.05, period = 2.0, amplitude = 0.0, ramp = 0.0;
  /// The unit start direction, made orthogonal to the axis.
  Eigen::Vector3d startUnit() const;
  /// The circle whose first point is `start` (or whose centre is `center`), orientation R0.
  TaskTrajectory from(const Eigen::Vector3d& start, const Eigen::Matrix3d& R0,
                      const std::optional<Eigen::Vector3d>& center = std::nullopt) const;
};

/// [controller] type = "operational-space" (docs/simulation.md).
struct OscScenario {
  std::string tip;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  OperationalSpaceGains gains;
  std::string force_axes = "all-motion";
  Eigen::Vector3d force_frame_rpy = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 1> desired_force = Eigen::Matrix<double, 6, 1>::Zero();
  NullSpaceInverse null_space = NullSpaceInverse::dynamicallyConsistent();
  std::optional<Eigen::VectorXd> posture;
  std::string trajectory = "hold";  ///< "hold" | "circle"
  std::optional<Eigen::Vector3d> position, rpy, center;  ///< default: the initial pose
  CircleSpec circle;
  InertialEdit estimate;  ///< the controller's model error, applied to the robot in memory (identity: exact)
  std::optional<Eigen::Matrix<double, 6, 1>> force_step;  ///< desired force after force_step_time
  double force_step_time = 0.0;
};

/// [controller] type = "singularity" (docs/singularities.md): a straight line of the operational
/// point, from the pose of q0 to the pose of line.end_q, or (line.through_q) the line whose
/// midpoint is the pose of through_q, started at the reflection of end_q's pose through it
/// (solved by inverse kinematics from q0).
struct SingularityScenario {
  std::string tip;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::string task = "full";
  SingularityControlOptions options;  ///< robot: filled in from the URDF's file name
  std::optional<Eigen::VectorXd> posture;
  Eigen::VectorXd end_q;
  std::optional<Eigen::VectorXd> through_q;
  double start_time = 0.2, move_duration = 1.5, dwell = 0.3;
  bool back_and_forth = false;
};

/// [controller] type = "dextrous" on a [robot] type = "macro-mini" system: the operational
/// point of the shipped system follows a circle that starts at its initial position.
struct DextrousScenario {
  DextrousGains gains;
  CircleSpec circle{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), 0.1, 4.0, 0.0};
};

/// [controller] type = "augmented-object" on a [robot] type = "multi-arm" system: the object's
/// operational point follows a circle that starts where it is (radius 0: hold).
struct AugmentedScenario {
  AugmentedObjectGains gains;
  double squeeze = 0.0;  ///< tension between grasps 1 and 2 (N)
  double estimate_mass_scale = 1.0;  ///< the controller's estimate of every link's and the object's mass, as a multiple
  CircleSpec circle{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), 0.0, 4.0, 0.0};  ///< radius 0, amplitude 0: hold
};

struct Scenario {
  std::string path, name, description;
  // [robot]
  std::string robot;            ///< shipped name or URDF path (resolved), or the arm of a dual-arm system
  bool dual_arm = false;
  std::optional<ShippedMacroMini> macro_mini;  ///< [robot] type = "macro-mini": the system (shipped or a user registry's)
  std::optional<ShippedMultiArm> multi_arm;    ///< [robot] type = "multi-arm": the closed chain (shipped or a user registry's)
  std::vector<std::string> systems_files;      ///< the user registries the system was looked up in (absolute)
  DualArmSpec dual;             ///< when dual_arm
  std::optional<Eigen::VectorXd> q0, qdot0;
  Eigen::Vector3d gravity{0, 0, -9.81};
  // [controller]
  std::string controller = "none";  ///< "none" | "joint-pd" | "operational-space" | "singularity"
  std::optional<OscScenario> osc;
  std::optional<SingularityScenario> singularity;
  std::optional<DextrousScenario> dextrous;
  std::optional<AugmentedScenario> augmented;
  std::optional<Eigen::VectorXd> q_desired;  ///< default: q0's actuated joints
  Eigen::VectorXd kp, kd;       ///< one value (all joints) or one per actuated joint
  bool gravity_compensation = true;
  double servo_rate = 1000.0, parameter_rate = 0.0;
  // [environment], [sensor]
  std::vector<ContactSurface> surfaces;
  std::vector<ContactPoints> contacts;
  std::optional<ForceSensorSpec> sensor;
  // [integrator]
  IntegratorOptions integrator;
  // [run]
  double duration = 1.0, output_rate = 100.0;
  unsigned seed = 1;
  std::optional<OperationalPoint> record_point;
  /// Honest simulation by default: the URDF's position limits act as stops (ModelOptions::
  /// joint_stops) and its effort limits clamp the commanded torque (SimulationOptions::
  /// effort_limits); [run] joint_stops = false / effort_limits = false turn either off.
  bool joint_stops = true, effort_limits = true;
  JointStops stops{true, 1000.0, 0.5};  ///< [run] stop_frequency (rad/s), stop_dissipation (s/rad)

  /// file:line for a key ("robot.q0"), for errors found after loading the robot.
  std::map<std::string, int> lines;
  std::string where(const std::string& key) const;
};

/// Throws UsageError naming the file, the line and the key. Systems and robots are looked up in
/// `registry` (default: the shipped ones) plus the scenario's own `[robot] systems` file
/// (relative to the scenario).
Scenario loadScenario(const std::string& path);
Scenario loadScenario(const std::string& path, const SystemRegistry& registry);

}  // namespace opspace::studies
