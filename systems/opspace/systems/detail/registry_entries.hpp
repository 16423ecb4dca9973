#pragma once
// Internal to systems/: one registry entry parsed from its TOML table (paths relative to `dir`,
// errors naming the file, the line, the table and the key). The shipped registries and user
// registries (SystemRegistry::addFile) share these.

#include <filesystem>
#include <string>

#include <toml++/toml.h>

#include <opspace/io/detail/toml_reader.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::detail {

ShippedRobot parseRobotEntry(const TomlReader& reader, const std::filesystem::path& dir, const std::string& name,
                             const toml::table& t);
ShippedMacroMini parseMacroMiniEntry(const TomlReader& reader, const std::filesystem::path& dir, const std::string& name,
                                     const toml::table& t);
ShippedMultiArm parseMultiArmEntry(const TomlReader& reader, const std::filesystem::path& dir, const std::string& name,
                                   const toml::table& t);

}  // namespace opspace::detail
