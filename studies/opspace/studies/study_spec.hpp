#pragma once
// Study specs (issue #9): a TOML file names the system, the sweep, the quantities to record and
// the plot. Built-in studies are the files in studies/specs/ (registered by name: the file's
// stem), so adding a study is one spec file, and adding a quantity is one entry in
// analysis/sweep_quantities. docs/studies.md lists every key.
//
//   [study]      name, description, seed, chunk (samples per checkpoint), plot
//   [system]     type = "arm" (robot, tip, point, task, gravity) | "macro-mini" (system) |
//                "multi-arm" (system): its sweep coordinates are the object pose offsets from the
//                nominal pose, object_x/y/z (m) and object_roll/pitch/yaw (rad; planar
//                systems: x, y, yaw), with random joint speeds per sample
//   [sweep]      method = "grid" | "random" | "halton"; samples (random, halton) or points
//                (grid, per swept coordinate); coordinates = "all" or a list of names; fixed
//                (the full q for the coordinates that are not swept; default mid-range);
//                [sweep.ranges] name = [lo, hi] (default: the joint limits, else [-pi, pi])
//   [[parameter]] name = "mass_scale" | "mini_mass_scale" | "link_mass_scale" (with link = "..."),
//                values = [...]: an outer sweep (each value with the same configurations)
//   [record]     quantities = [...], directions = [[x, y, z], ...] (effective_mass)

#include <Eigen/Core>
#include <cstdint>
#include <map>

#include <opspace/systems/system_registry.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace opspace::studies {

enum class SweepMethod { Grid, Random, Halton };
const char* toString(SweepMethod m);

struct ParameterAxis {
  std::string name;             ///< mass_scale | mini_mass_scale | link_mass_scale | grasp_width | object_mass_scale
  std::string link;             ///< link_mass_scale: the link (as the model names it)
  std::vector<double> values;   ///< each > 0
  int line = 0;
  std::string column() const { return "param_" + name + (link.empty() ? "" : "_" + link); }
};

struct StudySpec {
  std::string path, text;       ///< the file and its bytes (for the manifest and resume checks)
  std::string name, description, plot;
  std::string plot_plane;           ///< ellipses: x-y, x-z or y-z (empty: x-y for planar tasks, else x-z)
  std::uint64_t seed = 20261213;
  long chunk = 256;
  // [system]
  std::string system_type = "arm";  ///< arm | macro-mini | multi-arm
  std::string robot;                ///< arm: shipped name or URDF path (resolved); macro-mini: the system
  std::string robot_label;          ///< as written in the spec
  std::optional<ShippedMacroMini> macro_mini;  ///< macro-mini: the system (shipped or a user registry's)
  std::optional<ShippedMultiArm> multi_arm;    ///< multi-arm: the closed chain (shipped or a user registry's)
  std::vector<std::string> systems_files;      ///< the user registries names were looked up in (absolute)
  std::string base_dir;                        ///< where the spec's relative paths start (absolute)
  std::string tip, task = "full";
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
  // [sweep]
  SweepMethod method = SweepMethod::Random;
  long samples = 0;                 ///< random, halton
  long points = 0;                  ///< grid: per swept coordinate
  bool all_coordinates = true;
  std::vector<std::string> coordinates;  ///< when not all
  std::optional<Eigen::VectorXd> fixed;
  std::map<std::string, std::pair<double, double>> ranges;
  std::map<std::string, int> lines;      ///< "sweep.coordinates", ... -> line, for later errors
  std::vector<ParameterAxis> parameters;
  // [record]
  std::vector<std::string> quantities;
  std::vector<Eigen::Vector3d> directions;

  /// "file:line: key" for errors found after parsing (line 0: file only).
  std::string where(const std::string& key) const;
};

/// Throws UsageError naming the file, the line, the key and the expected form. Robots and systems
/// are looked up in `registry` (default: the shipped ones) plus the spec's own `[system] systems`
/// file; relative paths start at `base_dir` (default: the spec's folder; `study merge` gives the
/// original spec's, since a run folder holds a copy of the spec).
StudySpec parseStudySpec(const std::string& path);
StudySpec parseStudySpec(const std::string& path, const SystemRegistry& registry, const std::string& base_dir = "");

/// studies/specs in the source tree.
std::string studySpecsDirectory();
/// A built-in study's name or a spec path -> the path. Throws UsageError listing the names.
std::string resolveStudySpec(const std::string& name_or_path);
/// The built-in study names, sorted.
std::vector<std::string> builtinStudies();

}  // namespace opspace::studies
