#pragma once
// Internal to systems/: a TOML array of numbers as an Eigen vector, with errors naming `where`.

#include <toml++/toml.h>

#include <Eigen/Core>
#include <stdexcept>
#include <string>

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

}  // namespace opspace::detail
