#pragma once
// Internal: reading TOML inputs (scenarios, study specs, the shipped-system registries) with
// errors that name the file, the line, the key and the expected form:
//   "studies/specs/x.toml:12: [sweep] method: expected grid, random or halton, got 'sobol'"
// Every failure is a BadInput (exit code 2). Includers link tomlplusplus themselves; no public
// header includes this one.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <toml++/toml.h>

#include <opspace/errors.hpp>

namespace opspace::detail {

class TomlReader {
 public:
  explicit TomlReader(std::string path) : path_(std::move(path)) {}
  const std::string& path() const { return path_; }

  /// Parses a TOML file; a syntax error names the file and the line.
  static toml::table parseFile(const std::string& path) {
    try {
      return toml::parse_file(path);
    } catch (const toml::parse_error& e) {
      throw BadInput(path + ":" + std::to_string(e.source().begin.line) + ": TOML syntax: " + std::string(e.description()));
    }
  }

  [[noreturn]] void fail(const toml::node* node, const std::string& key, const std::string& problem) const {
    const int line = node ? static_cast<int>(node->source().begin.line) : 0;
    throw BadInput(path_ + (line > 0 ? ":" + std::to_string(line) : "") + ": " + key + ": " + problem);
  }
  int line(const toml::node* node) const { return node ? static_cast<int>(node->source().begin.line) : 0; }

  const toml::table* table(const toml::table& root, const std::string& name, bool required) const {
    const toml::node* n = root.get(name);
    if (!n) {
      if (required) fail(&root, "[" + name + "]", "missing table");
      return nullptr;
    }
    if (!n->is_table()) fail(n, "[" + name + "]", "expected a table");
    return n->as_table();
  }
  void onlyKeys(const toml::table& t, const std::string& section, const std::set<std::string>& known) const {
    for (const auto& [k, v] : t)
      if (!known.count(std::string(k.str()))) {
        std::string list;
        for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
        fail(&v, section + " " + std::string(k.str()), "unknown key (known: " + list + ")");
      }
  }
  std::optional<double> number(const toml::table& t, const std::string& section, const std::string& key) const {
    const toml::node* n = t.get(key);
    if (!n) return std::nullopt;
    if (!n->is_number()) fail(n, section + " " + key, "expected a number");
    const double v = numberValue(*n, section + " " + key);
    if (!std::isfinite(v)) fail(n, section + " " + key, "must be finite");
    return v;
  }
  double positive(const toml::table& t, const std::string& section, const std::string& key, double fallback) const {
    const auto v = number(t, section, key);
    if (v && !(*v > 0)) fail(t.get(key), section + " " + key, "must be positive, got " + std::to_string(*v));
    return v.value_or(fallback);
  }
  double nonNegative(const toml::table& t, const std::string& section, const std::string& key, double fallback) const {
    const auto v = number(t, section, key);
    if (v && !(*v >= 0)) fail(t.get(key), section + " " + key, "must be >= 0, got " + std::to_string(*v));
    return v.value_or(fallback);
  }
  std::optional<std::string> string(const toml::table& t, const std::string& section, const std::string& key) const {
    const toml::node* n = t.get(key);
    if (!n) return std::nullopt;
    if (!n->is_string()) fail(n, section + " " + key, "expected a string");
    return n->value<std::string>().value();
  }
  std::optional<bool> boolean(const toml::table& t, const std::string& section, const std::string& key) const {
    const toml::node* n = t.get(key);
    if (!n) return std::nullopt;
    if (!n->is_boolean()) fail(n, section + " " + key, "expected true or false");
    return n->value<bool>().value();
  }
  /// A list of numbers (or, with `scalar_ok`, one number: returned as a 1-vector).
  std::optional<Eigen::VectorXd> numbers(const toml::table& t, const std::string& section, const std::string& key,
                                         int expected = -1, bool scalar_ok = false) const {
    const toml::node* n = t.get(key);
    if (!n) return std::nullopt;
    if (scalar_ok && n->is_number()) return Eigen::VectorXd::Constant(1, *number(t, section, key));
    if (!n->is_array()) fail(n, section + " " + key, scalar_ok ? "expected a number or a list of numbers" : "expected a list of numbers");
    const toml::array& a = *n->as_array();
    Eigen::VectorXd v(static_cast<Eigen::Index>(a.size()));
    for (size_t i = 0; i < a.size(); ++i) {
      if (!a[i].is_number()) fail(&a[i], section + " " + key, "entry " + std::to_string(i + 1) + " is not a number");
      v(static_cast<Eigen::Index>(i)) = numberValue(a[i], section + " " + key + " entry " + std::to_string(i + 1));
      if (!std::isfinite(v(static_cast<Eigen::Index>(i))))
        fail(&a[i], section + " " + key, "entry " + std::to_string(i + 1) + " is not finite");
    }
    if (expected >= 0 && v.size() != expected)
      fail(n, section + " " + key, "expected " + std::to_string(expected) + " numbers, got " + std::to_string(v.size()));
    return v;
  }
  Eigen::Vector3d vec3(const toml::table& t, const std::string& section, const std::string& key, const Eigen::Vector3d& fallback) const {
    const auto v = numbers(t, section, key, 3);
    return v ? Eigen::Vector3d(*v) : fallback;
  }
  /// A required string; its absence names the table's line.
  std::string requiredString(const toml::table& t, const std::string& section, const std::string& key) const {
    const auto v = string(t, section, key);
    if (!v) fail(&t, section + " " + key, "required (a string)");
    return *v;
  }
  /// A required list of numbers (`expected` < 0: any length).
  Eigen::VectorXd requiredNumbers(const toml::table& t, const std::string& section, const std::string& key,
                                  int expected = -1) const {
    const auto v = numbers(t, section, key, expected);
    if (!v) fail(&t, section + " " + key, "required (a list of numbers)");
    return *v;
  }
  /// A number node (is_number()) as a double: an integer beyond 2^53, which no double holds
  /// exactly, is refused naming the line and `what`.
  double numberValue(const toml::node& n, const std::string& what) const {
    if (const auto* i = n.as_integer()) {
      const std::int64_t v = i->get();
      constexpr std::int64_t kExact = std::int64_t(1) << 53;
      if (v > kExact || v < -kExact)
        fail(&n, what, "integer " + std::to_string(v) + " is beyond 2^53, where doubles are no longer exact");
      return static_cast<double>(v);
    }
    return n.as_floating_point()->get();
  }

  /// f(name, table) for every top-level entry of a registry file (robots.toml, ...): each must
  /// be a table.
  template <class F>
  void forEachEntry(const toml::table& root, F f) const {
    for (const auto& [key, node] : root) {
      const std::string name(key.str());
      if (!node.is_table()) fail(&node, "[" + name + "]", "expected a table");
      f(name, *node.as_table());
    }
  }

 private:
  std::string path_;
};

}  // namespace opspace::detail
