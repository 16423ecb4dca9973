#pragma once
// Seeded random configurations. The seed is printed by every test that uses it and can be
// overridden with OPSPACE_TEST_SEED=<n> to replay a failure.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include <opspace/model/robot_model.hpp>

namespace opspace::test {

inline unsigned testSeed() {
  if (const char* s = std::getenv("OPSPACE_TEST_SEED")) return static_cast<unsigned>(std::strtoul(s, nullptr, 10));
  return 20261213u;
}

class RandomConfigurations {
 public:
  explicit RandomConfigurations(unsigned seed = testSeed()) : rng_(seed), seed_(seed) {
    ::testing::Test::RecordProperty("seed", static_cast<int>(seed));
  }
  unsigned seed() const { return seed_; }

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }

  /// Uniform inside the joint limits (unlimited joints: [-pi, pi]).
  Eigen::VectorXd q(const RobotModel& model) {
    const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
    Eigen::VectorXd q(model.nq());
    for (int i = 0; i < model.nq(); ++i)
      q(i) = uniform(std::isfinite(lo(i)) ? lo(i) : -M_PI, std::isfinite(hi(i)) ? hi(i) : M_PI);
    return q;
  }
  Eigen::VectorXd qdot(const RobotModel& model, double scale = 1.0) {
    Eigen::VectorXd v(model.nv());
    for (int i = 0; i < model.nv(); ++i) v(i) = uniform(-scale, scale);
    return v;
  }
  /// Random configurations plus the ones that hurt: every coordinate at its lower and at its
  /// upper limit (where finite).
  std::vector<Eigen::VectorXd> sweep(const RobotModel& model, int n_random) {
    std::vector<Eigen::VectorXd> out;
    for (int k = 0; k < n_random; ++k) out.push_back(q(model));
    const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
    Eigen::VectorXd at_lo = q(model), at_hi = q(model);
    for (int i = 0; i < model.nq(); ++i) {
      if (std::isfinite(lo(i))) at_lo(i) = lo(i);
      if (std::isfinite(hi(i))) at_hi(i) = hi(i);
    }
    out.push_back(at_lo);
    out.push_back(at_hi);
    return out;
  }

 private:
  std::mt19937_64 rng_;
  unsigned seed_;
};

}  // namespace opspace::test
