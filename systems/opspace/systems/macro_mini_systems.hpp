#pragma once
// The registry of shipped macro/mini systems (systems/macro_mini.toml).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include <opspace/model/macro_mini.hpp>
#include <opspace/dynamics/operational_point.hpp>

namespace opspace {

struct ShippedMacroMini {
  std::string name, description;
  MacroMiniSpec spec;
  std::string macro_path, mini_path;  ///< absolute
  std::string tip;                    ///< the mini's link (own name) carrying the point
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::string task = "full";
  Eigen::VectorXd nominal_q;          ///< [macro; mini]

  /// The operational point in the composed system (link "mini/<tip>").
  OperationalPoint operationalPoint() const;
  /// The operational point in the mini-alone model (link "<tip>").
  OperationalPoint miniPoint() const;
};

/// Parses the registry; throws BadInput naming the file, the line, the table and the key (an
/// unknown key is an error).
std::vector<ShippedMacroMini> loadShippedMacroMini(const std::string& registry_path);
std::vector<ShippedMacroMini> loadShippedMacroMini();  ///< systemsDirectory()/macro_mini.toml
/// Throws std::invalid_argument listing the shipped names.
ShippedMacroMini findShippedMacroMini(const std::string& name);

/// A macro/mini entry from one description of the whole (the mini already mounted): split at
/// `mini_first_joint` (splitMacroMini), the operational point on the mini's link `tip` (its name
/// in the file), nominal_q the zero configuration moved into the joint limits. Throws BadInput
/// naming the file: see splitMacroMini, a tip that is not a link of the mini, a bad task.
ShippedMacroMini macroMiniFromCombinedUrdf(const std::string& urdf_path, const std::string& mini_first_joint,
                                           const std::string& tip, const Eigen::Vector3d& point = Eigen::Vector3d::Zero(),
                                           const std::string& task = "full");

/// A composed, loaded macro/mini system.
struct MacroMiniModel {
  ShippedMacroMini shipped;
  MacroMiniSystem system;
  std::shared_ptr<RobotModel> model;
  CoordinatePartition partition;
};
MacroMiniModel loadMacroMini(const ShippedMacroMini& shipped, const ModelOptions& options = {});

/// The mini alone at a configuration q of the combined system: its base welded at the mount
/// frame's pose there (the mount link's frame composed with the mount transform), and the
/// mini's coordinates of q (the route Theorem 2's mini-alone matrix is checked against).
struct MiniAlone {
  RobotModel model;
  Eigen::VectorXd q;
};
MiniAlone miniAloneAt(const MacroMiniModel& mm, const Eigen::VectorXd& q);

/// The split of a combined description (macroMiniFromCombinedUrdf) checked against the file
/// loaded whole, the route `theorem2 --urdf` reports: A and J of the composed system at q
/// against those of `whole` (the combined file as one model) at the same joint values, its
/// coordinates matched by name: relative max-norm residuals of A and J, and the operational
/// point's pose (position in m plus the largest rotation-matrix entry difference), which A and J
/// do not see when the mini is moved by a constant offset along a prismatic macro.
struct SplitCheck {
  double A = 0, J = 0, pose = 0;
  static constexpr double kTolerance = 1e-10;
  bool passed() const { return A <= kTolerance && J <= kTolerance && pose <= kTolerance; }
};
/// The composed system's index of each coordinate of `whole` ("macro/<c>" or "mini/<c>" for
/// "<c>"). Throws BadInput when a coordinate is missing or the split has others.
std::vector<int> splitCoordinateIndex(const RobotModel& whole, const RobotModel& composed);
/// Throws BadInput for a q of the wrong size or coordinates that do not match.
SplitCheck checkSplit(const RobotModel& whole, const MacroMiniModel& mm, const Eigen::VectorXd& q);

}  // namespace opspace
