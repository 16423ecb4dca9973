#pragma once
// The one matrix comparison helper of the test suite (after Drake's CompareMatrices): the
// tolerance is derived from machine epsilon, the problem size and the size of the numbers,
// and a failure prints both sides and their difference.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <sstream>

namespace opspace::test {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// |actual - expected| <= abs_tol + rel_tol * max(|expected|_max, |actual|_max), elementwise
/// against the largest entry (a matrix-wide scale, so that expected zeros use the absolute part).
inline ::testing::AssertionResult matricesNear(const Eigen::MatrixXd& actual,
                                               const Eigen::MatrixXd& expected, double rel_tol,
                                               double abs_tol = 0.0) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols())
    return ::testing::AssertionFailure() << "size " << actual.rows() << "x" << actual.cols()
                                         << " vs " << expected.rows() << "x" << expected.cols();
  if (!actual.allFinite()) return ::testing::AssertionFailure() << "non-finite:\n" << actual;
  const double scale = std::max(expected.cwiseAbs().maxCoeff(), actual.cwiseAbs().maxCoeff());
  const double tol = abs_tol + rel_tol * scale;
  const Eigen::MatrixXd diff = actual - expected;
  const double worst = diff.size() ? diff.cwiseAbs().maxCoeff() : 0.0;
  if (worst <= tol) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(17);
  os << "max |difference| " << worst << " > tolerance " << tol << " (rel " << rel_tol
     << " x scale " << scale << " + abs " << abs_tol << ")\nactual:\n"
     << actual << "\nexpected:\n"
     << expected << "\ndifference:\n"
     << diff;
  return ::testing::AssertionFailure() << os.str();
}

/// Round-off tolerance for a result computed by O(n) operations on numbers of size ~1, with
/// a condition number `cond` amplifying it.
inline double roundoff(int n, double cond = 1.0) { return 64.0 * n * kEps * cond; }

}  // namespace opspace::test
