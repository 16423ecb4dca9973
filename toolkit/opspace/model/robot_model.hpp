#pragma once
// RobotModel: what the robot *is* (immutable after loading). A URDF tree becomes a Simbody
// MultibodySystem; what depends on (q, qdot) lives in a SimTK::State the caller owns.
//
// Conventions (docs/conventions.md):
//  * The base frame is the URDF root link's frame, which is Simbody's Ground.
//  * q lists the generalized coordinates of the movable, non-mimic joints in the order the
//    joints appear in the URDF document ("independent coordinates"). A floating joint has
//    7 q (qw qx qy qz x y z) and 6 speeds (wx wy wz vx vy vz, both in the parent frame).
//  * Mimic joints are Simbody CoordinateCoupler constraints; their values follow from q.
//  * Gravity defaults to (0, 0, -9.81) m/s^2 in the base frame.

#include <limits>
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opspace/model/inertial_edit.hpp>
#include <opspace/model/model_error.hpp>

namespace SimTK {
class MultibodySystem;
class SimbodyMatterSubsystem;
class GeneralForceSubsystem;
class State;
class MobilizedBodyIndex;
}  // namespace SimTK

namespace opspace {

namespace detail {
struct ParsedUrdf;
}  // namespace detail

enum class JointType { Revolute, Continuous, Prismatic, Fixed, Floating, Planar };
const char* toString(JointType t);

enum class FixedJointPolicy {
  Merge,  ///< a fixed child's mass is merged into its parent's body (fewer bodies, faster)
  Weld,   ///< a fixed child becomes its own Simbody body on a Weld mobilizer
};

/// A loop closure URDF cannot express: frame F_a on link_a and frame F_b on link_b are welded
/// together (SimTK::Constraint::Weld, 6 constraint equations). Frames are given by their
/// orientation and origin in the link frame.
struct LoopWeld {
  std::string name;
  std::string link_a;
  Eigen::Matrix3d R_a = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_a = Eigen::Vector3d::Zero();
  std::string link_b;
  Eigen::Matrix3d R_b = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_b = Eigen::Vector3d::Zero();
};

struct LinkFrame;
/// What a model extension may add to the system before its topology is fixed.
struct ModelBuild {
  SimTK::SimbodyMatterSubsystem& matter;
  SimTK::GeneralForceSubsystem& forces;
  std::function<LinkFrame(const std::string&)> link;  ///< throws std::invalid_argument
};

/// Joint position limits as compliant stops in the simulated (forward) dynamics. For each
/// independent revolute or prismatic coordinate with finite limits, past a limit by d > 0:
///   tau = -sign * k d (1 + c ddot),  clamped to push the joint back only (Hunt-Crossley),
/// with ddot the rate of penetration and k = frequency^2 * A_jj(q = 0) (the joint's own
/// inertia at the zero configuration, so a stop rings at about `frequency` whatever the link).
/// The operational-space model (A, b, g, J and what is formed from them) never sees the stops:
/// they are a force element of the simulated system, like contact.
struct JointStops {
  bool enabled = false;
  double frequency = 1000.0;  ///< rad/s
  double dissipation = 0.5;   ///< c, s per rad (or s/m)
};

struct ModelOptions {
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< in the base (root link) frame, m/s^2
  JointStops joint_stops;                    ///< off: limits are not enforced by the dynamics
  FixedJointPolicy fixed_joints = FixedJointPolicy::Merge;
  std::vector<LoopWeld> loop_welds;          ///< closed chains
  /// Extra force elements (e.g. toolkit/sim/contact), added before realizeTopology().
  std::vector<std::function<void(const ModelBuild&)>> extensions;
};

struct JointInfo {
  std::string name;
  JointType type = JointType::Fixed;
  std::string parent_link, child_link;
  Eigen::Vector3d axis{0, 0, 1};  ///< unit axis in the joint frame (normalised on load)
  int nq = 0, nu = 0;             ///< 0 for fixed and mimic joints in the independent view
  int q_index = -1, u_index = -1; ///< first index into the independent q and speeds
  double lower = -std::numeric_limits<double>::infinity(), upper = std::numeric_limits<double>::infinity();  ///< position limits (rad or m)
  double effort = std::numeric_limits<double>::infinity(), velocity = std::numeric_limits<double>::infinity();
  std::optional<std::string> mimic_of;  ///< set for mimic joints
  double mimic_multiplier = 1.0, mimic_offset = 0.0;
};

/// Where a URDF link lives in the Simbody system: its body and its frame in that body.
struct LinkFrame {
  int body = 0;                        ///< SimTK::MobilizedBodyIndex value (0 = Ground)
  Eigen::Matrix3d R_BL = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_BL = Eigen::Vector3d::Zero();
};

/// A URDF <visual> element of a link: what a viewer draws (docs/viewer.md). Meshes keep the
/// filename as the URDF writes it (package://, file:// or a path relative to the URDF file).
struct LinkVisual {
  enum class Shape { Box, Cylinder, Sphere, Mesh };
  std::string link;
  Shape shape = Shape::Box;
  /// box: the three edge lengths; cylinder: radius, length (along its z), 0; sphere: radius, 0, 0
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  std::string mesh;                                  ///< mesh: the filename as written
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();   ///< mesh: the scale per axis
  Eigen::Matrix3d R_LV = Eigen::Matrix3d::Identity();  ///< the geometry's frame in the link frame
  Eigen::Vector3d p_LV = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector4d> rgba;               ///< the material's colour, when the URDF gives one
};

class RobotModel {
 public:
  /// Loads a URDF file. Throws ModelError naming the file, element and problem.
  static RobotModel fromUrdfFile(const std::string& path, const ModelOptions& options = {});
  /// Loads URDF text; `source` names it in messages.
  static RobotModel fromUrdfString(const std::string& xml, const std::string& source,
                                   const ModelOptions& options = {});

  /// The same robot with its mass properties edited in memory (the URDF is not parsed again;
  /// Simbody's system is rebuilt from the parsed description). Edits accumulate: on an edited
  /// model, `edit` is applied after the model's own. Options, name, source and warnings are
  /// kept. Throws BadInput naming the source for a non-positive or non-finite factor, a
  /// negative or non-finite mass, a non-finite point, or an unknown link.
  RobotModel withInertialEdit(const InertialEdit& edit) const;
  /// The edits applied to the URDF's mass properties, in order (empty as loaded).
  const std::vector<InertialEdit>& inertialEdits() const;

  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;
  ~RobotModel();

  const std::string& name() const;
  const std::string& source() const;
  const std::vector<ModelWarning>& warnings() const;
  const ModelOptions& options() const;

  /// Independent coordinate / speed counts (what A, J, q and qdot are sized by).
  int nq() const;
  int nv() const;
  /// Counts of the underlying Simbody system (include mimic joints).
  int nqSimbody() const;
  int nuSimbody() const;

  /// Joints in URDF document order (all of them, fixed included).
  const std::vector<JointInfo>& joints() const;
  const JointInfo& joint(const std::string& name) const;  ///< throws std::out_of_range
  /// Name of each independent speed ("j1", or "free/wx" for floating joints).
  const std::vector<std::string>& speedNames() const;
  const std::vector<std::string>& coordinateNames() const;
  /// Position limits per independent coordinate (±inf when unlimited).
  Eigen::VectorXd lowerLimits() const;
  Eigen::VectorXd upperLimits() const;

  bool hasLink(const std::string& link) const;
  LinkFrame linkFrame(const std::string& link) const;  ///< throws std::invalid_argument
  std::vector<std::string> linkNames() const;          ///< document order
  /// Every link's <visual> elements, links in document order (empty for a URDF without any).
  std::vector<LinkVisual> visuals() const;
  /// The origin of each URDF joint's frame in its parent link's frame, by joint (document order
  /// as joints()): what a viewer draws between links when they have no visual geometry.
  std::vector<Eigen::Vector3d> jointOrigins() const;
  /// Each link's frame in the base frame at q (nq values, quaternions normalised as
  /// normalizedQ does), in linkNames() order: rotation R_GL in .first, origin p_GL in .second.
  /// Throws BadInput for a wrong size or a non-finite value.
  std::vector<std::pair<Eigen::Matrix3d, Eigen::Vector3d>> linkPoses(const Eigen::VectorXd& q) const;

  /// S maps independent speeds to Simbody speeds: u = S v (identity without mimic joints).
  const Eigen::MatrixXd& speedMap() const;
  bool hasMimicJoints() const;

  const SimTK::MultibodySystem& system() const;
  const SimTK::SimbodyMatterSubsystem& matter() const;
  /// Number of loop welds (ModelOptions::loop_welds), each 6 constraint equations.
  int loopWeldCount() const;

  /// A default state (q = 0 with unit quaternions), realized to Stage::Model.
  SimTK::State defaultState() const;
  /// Writes q (size nq) and qdot (size nv) into the state, derives the mimic coordinates,
  /// and realizes to Stage::Velocity. Throws std::invalid_argument on size mismatch or NaN.
  void setState(SimTK::State& state, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const;
  /// Reads the independent q and qdot back from a state.
  Eigen::VectorXd q(const SimTK::State& state) const;
  /// q as setState uses it: each floating joint's quaternion (qw, qx, qy, qz) divided by its
  /// norm. Throws BadInput for a wrong size, a non-finite value or a zero quaternion.
  Eigen::VectorXd normalizedQ(const Eigen::VectorXd& q) const;
  Eigen::VectorXd qdot(const SimTK::State& state) const;
  /// Independent accelerations from a state realized to Stage::Acceleration.
  Eigen::VectorXd qddot(const SimTK::State& state) const;
  /// Sets the applied generalized forces (size nv, acting on the independent coordinates).
  void setJointForces(SimTK::State& state, const Eigen::VectorXd& tau) const;
  /// Applies the wrench [f; m] (base frame; m about the point) at the point p_L of a link,
  /// replacing any wrench set before on that link's body. The state must be realized to
  /// Stage::Position. Throws std::invalid_argument for an unknown link or the base.
  void setLinkWrench(SimTK::State& state, const std::string& link, const Eigen::Vector3d& p_L,
                     const Eigen::Matrix<double, 6, 1>& wrench) const;
  /// Removes every wrench set by setLinkWrench.
  void clearLinkWrenches(SimTK::State& state) const;

 private:
  struct Impl;
  explicit RobotModel(std::unique_ptr<Impl> impl);
  static RobotModel build(std::shared_ptr<const detail::ParsedUrdf> parsed, const ModelOptions& options,
                          std::vector<InertialEdit> edits);
  void describeInertiaRepairs();  ///< appends each inertia repair's effect on A to its warning
  std::unique_ptr<Impl> impl_;
};

}  // namespace opspace
