#pragma once
// Where opspace finds its data: the shipped systems (systems/robots.toml, macro_mini.toml,
// multi_arm.toml, models/), the built-in study specs (studies/specs), the scenarios
// (studies/scenarios) and the plot scripts (studies/plots).
//
// No path is compiled into a binary. The folder is, in this order:
//   1. $OPSPACE_DATA_DIR, when set (a user's own copy; it must hold systems/robots.toml);
//   2. <dir of libopspace_integrators.so>/../share/opspace: beside the installed library
//      (P/lib -> P/share/opspace), and in a build tree (build/toolkit -> build/share/opspace,
//      which the build links to the sources).
// $OPSPACE_SYSTEMS_DIR still overrides the systems folder alone (systemsDirectory()).

#include <filesystem>
#include <string>

namespace opspace {

/// The data folder (see above). Throws BadInput naming $OPSPACE_DATA_DIR when it is set to a
/// folder without systems/robots.toml, and std::runtime_error listing what was searched when no
/// data folder is found (a broken installation).
std::filesystem::path dataDirectory();

/// dataDirectory() / relative, which must exist. Throws std::runtime_error naming the path.
std::filesystem::path dataPath(const std::string& relative);

}  // namespace opspace
