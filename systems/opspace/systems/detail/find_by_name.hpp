#pragma once
// Internal to systems/: looking up a shipped entry (robot, macro/mini or multi-arm system).

#include <opspace/errors.hpp>

#include <string>
#include <vector>

namespace opspace::detail {

/// The entry called `name`; throws BadInput listing the names ("'x' is not a shipped <what>
/// (a, b)").
template <class T>
T findByName(const std::vector<T>& all, const std::string& name, const std::string& what) {
  std::string names;
  for (const auto& e : all) {
    if (e.name == name) return e;
    names += (names.empty() ? "" : ", ") + e.name;
  }
  throw BadInput("'" + name + "' is not a shipped " + what + " (" + names + ")");
}

}  // namespace opspace::detail
