#pragma once
// Internal to systems/: reading the TOML registries (robots.toml, macro_mini.toml,
// multi_arm.toml), with errors naming the file, the table and the field.

#include <toml++/toml.h>
#include <opspace/errors.hpp>

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

namespace opspace::detail {

inline Eigen::VectorXd tomlNumbers(const toml::array& a, const std::string& where) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(a.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    auto x = a[i].value<double>();
    if (!x) throw std::runtime_error(where + "[" + std::to_string(i) + "] is not a number");
    v(static_cast<Eigen::Index>(i)) = *x;
  }
  return v;
}

/// Calls f(name, where, table) for every top-level table of the registry file.
template <class F>
void forEachRegistryEntry(const std::string& path, F f) {
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(path + ": " + std::string(e.description()));
  }
  for (const auto& [key, node] : tbl) {
    const std::string name(key.str());
    const std::string where = path + ": [" + name + "]";
    const toml::table* t = node.as_table();
    if (!t) throw std::runtime_error(where + " is not a table");
    f(name, where, *t);
  }
}

inline std::string requiredText(const toml::table& t, const char* field, const std::string& where) {
  const auto v = t[field].value<std::string>();
  if (!v) throw std::runtime_error(where + ": missing string field '" + field + "'");
  return *v;
}

/// A required array of numbers (`expected` < 0: any length).
inline Eigen::VectorXd requiredNumbers(const toml::table& t, const char* field, const std::string& where,
                                       int expected = -1) {
  const toml::array* a = t[field].as_array();
  if (!a) throw std::runtime_error(where + ": missing array field '" + field + "'");
  const Eigen::VectorXd v = tomlNumbers(*a, where + "." + field);
  if (expected >= 0 && v.size() != expected)
    throw std::runtime_error(where + "." + field + " needs " + std::to_string(expected) + " numbers");
  return v;
}

/// An optional 3-vector (`fallback` when absent).
inline Eigen::Vector3d optionalVec3(const toml::table& t, const char* field, const std::string& where,
                                    const Eigen::Vector3d& fallback = Eigen::Vector3d::Zero()) {
  return t[field].as_array() ? Eigen::Vector3d(requiredNumbers(t, field, where, 3)) : fallback;
}

/// The entry called `name`; throws std::invalid_argument listing the names ("'x' is not a
/// shipped <what> (a, b)").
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
