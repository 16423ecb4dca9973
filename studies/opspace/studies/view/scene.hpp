#pragma once
// Scenes for the 3-D viewer (docs/viewer.md): what `opspace view`, the paper report and
// opspace.view() in Python draw, as the JSON the page's player (studies/viewer/src/viewer.js)
// reads. A scene holds the robot's links with their shapes in the link frame, one frame per
// configuration (a pose per link and the overlays: ellipsoids, arrows, markers, a banner), keys
// that say how the ellipsoids are scaled, notices and the camera.
//
//   opspace::studies::RobotScene scene(robot, options);        // the links' shapes, once
//   scene.addConfiguration(q, points);                         // a frame: poses + ellipsoids
//   std::string j = scene.json("Panda at q");                  // JSON text; the camera from every frame
//   std::string html = viewerPage({j}, "Panda");               // one self-contained page
//
// Links are drawn from the URDF's <visual> geometry (box, cylinder, sphere; STL or COLLADA
// meshes that a package path resolves); a link without any, or whose mesh cannot be found or
// read, is drawn as capsules from its frame to its child joints' frames, with a notice.
//
// The ellipsoids follow the paper's 2-D figures: the ellipsoid u^T M^-1 u = 1 of an effective
// mass matrix M, so a principal axis of mass m has semi-axis s sqrt(m), s in m per sqrt(kg)
// (translational, from the force rows of Lambda^-1) or m per sqrt(kg m^2) (rotational); each
// scene has one s per kind, stated in its key. An infinite mass (a singular direction) is drawn
// capped and dashed.

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opspace/dynamics/operational_point.hpp>
#include <opspace/model/macro_mini.hpp>
#include <opspace/model/multi_arm.hpp>
#include <opspace/model/robot_model.hpp>

namespace opspace::studies {

struct SceneOptions {
  /// Where package://NAME/... meshes are found: "NAME=DIR" (DIR is the package) or "DIR" (a
  /// folder holding the package NAME, or the package itself when its name is NAME).
  std::vector<std::string> package_paths;
  bool joint_frames = false;       ///< the link frames shown from the start (the page can toggle them)
  double translational_scale = 0;  ///< s of the translational ellipsoids, m / sqrt(kg); 0: chosen
  double rotational_scale = 0;     ///< s of the rotational ones, m / sqrt(kg m^2); 0: chosen
  bool rotational = true;          ///< draw the rotational ellipsoid where the task has rotation rows
  double eta = 0.05;               ///< the neighbourhoods' half-width D_s (eq. 28)
  int width = 720, height = 480;   ///< the drawing's size in pixels
  std::size_t max_mesh_bytes = std::size_t{64} << 20;  ///< mesh file bytes embedded in one scene, at most
};

/// Throws BadInput naming the option for a bad value.
void validate(const SceneOptions& options);

/// An ellipsoid overlay: centre, unit principal directions, semi-axes (m) and the values (kg or
/// kg m^2) they stand for; `infinite[k]` where the mass is infinite and the semi-axis is capped.
struct SceneEllipsoid {
  std::string kind;   ///< "translational" | "rotational" | another label (e.g. "mini alone")
  std::string label;  ///< for the legend
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< column k: the direction of axis k (base frame)
  Eigen::Vector3d values = Eigen::Vector3d::Zero();    ///< the principal masses (inf allowed)
  std::string colour = "#2a7fd4";
  double opacity = 0.35;  ///< an enclosing ellipsoid is drawn fainter, so that the inner ones show
};

/// The principal effective masses of a 3 x 3 block of Lambda^-1 (the inverse of an effective
/// mass matrix): m_k = 1 / mu_k with mu_k its eigenvalues, +inf where mu_k <= 1e-12 max mu.
/// Directions are the eigenvectors (columns), largest mass first. Throws BadInput for a
/// non-finite or non-symmetric block.
SceneEllipsoid ellipsoidFromInverse(const Eigen::Matrix3d& inverse_block, const Eigen::Vector3d& centre,
                                    const std::string& kind);

/// The translational ellipsoid at `centre` of an effective-mass inverse given in the task's rows
/// (Lambda^-1, or the pseudo-inverse of a Lambda; it is symmetrized): the force rows' block, an
/// axis outside a planar task's force rows at zero mass (drawn flat, last), the axes turned by
/// R_BT into the base frame. Throws BadInput for a task without force rows or a wrong size.
SceneEllipsoid forceEllipsoid(const Eigen::MatrixXd& inverse, const TaskSelection& task, const Eigen::Matrix3d& R_BT,
                              const Eigen::Vector3d& centre, const std::string& kind = "translational");

class RobotScene {
 public:
  /// The links' shapes (visual geometry or capsules, meshes read and embedded). Throws BadInput
  /// for bad options; a missing or unreadable mesh is a notice, not an error.
  RobotScene(std::shared_ptr<const RobotModel> robot, SceneOptions options = {});
  ~RobotScene();
  RobotScene(RobotScene&&) noexcept;

  const RobotModel& robot() const;
  const std::vector<std::string>& notices() const;

  /// A frame at q (nq values): every link's pose, and for each point a marker with its
  /// translational ellipsoid, its rotational one (rows wx, wy, wz), the singular direction and,
  /// inside a neighbourhood D_s of a singularity factor, a ring and a banner naming it. `t` and
  /// `label` are shown under the scrub bar. Throws BadInput for a wrong q or an unknown link.
  /// Returns the frame's index.
  int addConfiguration(const Eigen::VectorXd& q, const std::vector<OperationalPoint>& points,
                       std::optional<double> t = std::nullopt, const std::string& label = "");
  /// A frame at q with the links' poses only; the caller adds its overlays (e.g. a run's arrows).
  int addPoses(const Eigen::VectorXd& q, std::optional<double> t = std::nullopt, const std::string& label = "");

  /// Overlays on frame `frame` (an index addConfiguration or addPoses returned).
  void addEllipsoid(int frame, const SceneEllipsoid& e);
  void addArrow(int frame, const Eigen::Vector3d& from, const Eigen::Vector3d& vector, const std::string& colour,
                const std::string& label = "");
  void addMarker(int frame, const Eigen::Vector3d& at, double radius, const std::string& colour);
  void addTriad(int frame, const Eigen::Matrix3d& R, const Eigen::Vector3d& p, double size);
  void setBanner(int frame, const std::string& text);
  /// An object drawn in every frame (e.g. a contact plane as a thin box), in the base frame.
  void addStaticBox(const Eigen::Matrix3d& R, const Eigen::Vector3d& p, const Eigen::Vector3d& size,
                    const std::string& colour, double opacity);
  /// A line of the legend.
  void addKey(const std::string& text);
  void addNotice(const std::string& text);
  /// A time plot beside the view: series against t (one value per entry of t).
  void addPlot(const std::string& title, const std::string& unit, const std::vector<double>& t,
               const std::vector<std::pair<std::string, std::vector<double>>>& series);
  int frameCount() const;

  /// The scene: links, frames, keys (the ellipsoid scales), notices, plots and a camera that
  /// sees every frame's links and overlays. The scales s are fixed here (SceneOptions, or chosen
  /// so that the 70th percentile of the ellipsoids' largest finite masses has its semi-axis at a
  /// quarter of the robot's size) and every semi-axis is s sqrt(value), capped at half the
  /// robot's size (flagged "capped"). `name` names the PNG snapshot.
  /// JSON text (format "opspace-scene", version 1; docs/viewer.md).
  std::string json(const std::string& title, const std::string& subtitle = "", const std::string& name = "") const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The viewer's bundle (three.js and the player), from dataDirectory()/viewer/opspace-viewer.js.
/// Throws IoError naming the file and how to build it when it is missing.
const std::string& viewerBundle();
/// The HTML elements of one view: a container and the scene's JSON (safe inside <script>);
/// a page holds any number of them and the bundle once (viewerPage, or the report).
std::string viewerElements(const std::string& scene_json);
/// One self-contained page: the views, then the bundle inline. Opens offline from disk.
std::string viewerPage(const std::vector<std::string>& scene_jsons, const std::string& title);

/// The scene of a simulation run folder (trajectory.csv and manifest.json, as `opspace
/// simulate` writes them): the system rebuilt from the manifest's scenario, one frame per
/// trajectory row (at most `max_frames`, evenly picked, the last row always kept), the
/// recorded point's ellipsoid and path, the measured force as an arrow, contact surfaces, and
/// time plots of the run (tracking error, torques, constraint errors). Throws BadInput naming
/// the folder and the problem: no manifest, not a simulation run, a missing or changed
/// scenario without the text to rebuild it, a trajectory without its q columns.
std::string runScene(const std::filesystem::path& folder, const SceneOptions& options = {}, int max_frames = 600);

/// The scene of a study run folder (samples.csv, spec.toml and manifest.json, as `opspace
/// study run` writes them) of an arm or a macro/mini: one frame per sample (at most
/// `max_frames`, evenly picked) with the point's ellipsoids, scrubbed rather than played.
/// Throws BadInput naming the folder and the problem, Unsupported for a multi-arm study.
std::string studyScene(const std::filesystem::path& folder, const SceneOptions& options = {}, int max_frames = 400);

/// A macro/mini system at q ([macro; mini]): the combined system with its point's translational
/// ellipsoid (blue) and, at the same point, the mini alone's (green: its base welded where the
/// mount frame is at q), so that Theorem 2 (section 6) is seen: the blue one lies inside.
/// Throws BadInput for a wrong q.
std::string macroMiniScene(const MacroMiniSpec& spec, const OperationalPoint& point, const OperationalPoint& mini_point,
                              const Eigen::VectorXd& q, SceneOptions options, const std::string& name);
/// A multi-arm closed chain with the object at (R_WO, p_WO) (Simbody's Assembler places the
/// arms): at the object's point, the augmented object's Lambda_+ (blue), each arm's Lambda_i and
/// the object's Lambda_L (Theorem 3, section 7), and the grasp frames as triads.
std::string multiArmScene(const MultiArmSpec& spec, const TaskSelection& task, const Eigen::Matrix3d& R_WO,
                             const Eigen::Vector3d& p_WO, const Eigen::Vector3d& gravity, SceneOptions options,
                             const std::string& name);

}  // namespace opspace::studies
