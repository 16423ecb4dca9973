#pragma once
// Eigen <-> JSON for results: matrices as lists of rows; non-finite numbers become null.

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <cmath>
#include <optional>

namespace opspace {

inline nlohmann::json toJson(double x) { return std::isfinite(x) ? nlohmann::json(x) : nullptr; }

inline nlohmann::json toJson(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(toJson(v(i)));
  return a;
}

inline nlohmann::json toJson(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json r = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) r.push_back(toJson(m(i, j)));
    rows.push_back(r);
  }
  return rows;
}

template <class T>
nlohmann::json toJson(const std::optional<T>& x) {
  return x ? toJson(*x) : nlohmann::json(nullptr);
}

}  // namespace opspace
