#pragma once
// The robots and systems a command can name: the shipped registries (systems/robots.toml,
// systems/macro_mini.toml, systems/multi_arm.toml) and any registries of your own added to
// them (docs/systems.md gives the format):
//
//   opspace::SystemRegistry reg = opspace::SystemRegistry::shipped();
//   reg.addFile("my_systems.toml");                 // --systems my_systems.toml on the CLI
//   const opspace::MacroMiniModel mm = opspace::loadMacroMini(reg.macroMini("my_arm_on_my_base"));
//
// A user registry holds entries of the three kinds in one file, told apart by their keys: a
// macro/mini system has `macro` (and `mini`, `mount_link`, ...), a multi-arm system has its
// `[[<name>.arm]]` tables, a robot has `urdf`. Paths are relative to the file. A name that is
// already registered (shipped or from an earlier file) is an error.

#include <string>
#include <vector>

#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace {

class SystemRegistry {
 public:
  /// Empty: no entries at all.
  SystemRegistry() = default;
  /// The shipped entries (systemsDirectory()).
  static SystemRegistry shipped();
  /// The shipped entries plus every file of `files`, in order.
  static SystemRegistry withFiles(const std::vector<std::string>& files);

  /// Adds every entry of a user registry. Throws BadInput naming the file (and the line, the
  /// table and the key): a missing or unreadable file, a TOML error, an entry of no known kind,
  /// a bad value, a missing URDF, or a name already registered. A file already added (the same
  /// absolute path) is not read again.
  void addFile(const std::string& path);

  const std::vector<ShippedRobot>& robots() const { return robots_; }
  const std::vector<ShippedMacroMini>& macroMiniSystems() const { return macro_mini_; }
  const std::vector<ShippedMultiArm>& multiArmSystems() const { return multi_arm_; }
  /// The entries the user registries added (after the shipped ones), in file order.
  std::vector<ShippedRobot> userRobots() const;
  std::vector<ShippedMacroMini> userMacroMiniSystems() const;
  std::vector<ShippedMultiArm> userMultiArmSystems() const;
  /// The user registries added, as given (absolute paths after addFile).
  const std::vector<std::string>& userFiles() const { return user_files_; }

  /// The entry called `name`; throws BadInput listing the registered names of that kind.
  ShippedRobot robot(const std::string& name) const;
  ShippedMacroMini macroMini(const std::string& name) const;
  ShippedMultiArm multiArm(const std::string& name) const;
  /// A registered robot's URDF, or `name_or_path` when it is a file; else throws BadInput.
  std::string resolveRobot(const std::string& name_or_path) const;

 private:
  std::vector<ShippedRobot> robots_;
  std::vector<ShippedMacroMini> macro_mini_;
  std::vector<ShippedMultiArm> multi_arm_;
  std::vector<std::string> user_files_;
  size_t shipped_robots_ = 0, shipped_macro_mini_ = 0, shipped_multi_arm_ = 0;  ///< the shipped entries come first
};

}  // namespace opspace
