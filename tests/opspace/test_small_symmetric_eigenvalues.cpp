// The report's fixed-size symmetric eigensolver (detail/small_symmetric_eigenvalues, #21)
// against spectra built in closed form (Q diag(lambda) Q^T with a random orthogonal Q) and
// against Eigen's SelfAdjointEigenSolver, for every size 1..6, on the matrices that hurt:
// repeated, zero and negative eigenvalues, condition numbers to 1e16, diagonal and already
// tridiagonal inputs, a zero column. The checker is shown to fail on named wrong solvers.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include <opspace/dynamics/detail/small_symmetric_eigenvalues.hpp>

namespace opspace::test {
namespace {

using Solver = std::function<bool(const double*, int, int, double*)>;

struct Case {
  Eigen::MatrixXd A;
  Eigen::VectorXd expected;  // ascending
};

Eigen::MatrixXd randomOrthogonal(int m, std::mt19937& rng) {
  std::normal_distribution<double> n01;
  Eigen::MatrixXd G(m, m);
  for (int i = 0; i < G.size(); ++i) G(i) = n01(rng);
  return Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
}

// Spectra known in closed form.
std::vector<Case> closedFormCases() {
  std::vector<Case> cases;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int m = 1; m <= detail::kSmallSymmetricMax; ++m) {
    for (int kind = 0; kind < 8; ++kind) {
      for (int rep = 0; rep < 25; ++rep) {
        Eigen::VectorXd lambda(m);
        for (int i = 0; i < m; ++i) {
          switch (kind) {
            case 0: lambda(i) = u(rng); break;                                      // mixed signs
            case 1: lambda(i) = std::pow(10.0, -16.0 * i / std::max(1, m - 1)); break;  // cond 1e16
            case 2: lambda(i) = i < m / 2 ? 2.5 : -1.0; break;                      // repeated
            case 3: lambda(i) = i == 0 ? 0.0 : 1.0 + i; break;                      // one zero (singular)
            case 4: lambda(i) = 3.0; break;                                         // a multiple of 1
            case 5: lambda(i) = 1e6 * (1 + 0.5 * u(rng)); break;                    // large, clustered
            case 6: lambda(i) = i == m - 1 ? 1.0 : 1e-9 * (1 + u(rng)); break;      // rank one + round-off
            default: lambda(i) = std::pow(10.0, 6 * u(rng)); break;                 // spread
          }
        }
        const Eigen::MatrixXd Q = randomOrthogonal(m, rng);
        Eigen::MatrixXd A = Q * lambda.asDiagonal() * Q.transpose();
        A = (0.5 * (A + A.transpose())).eval();
        std::sort(lambda.data(), lambda.data() + m);
        cases.push_back({A, lambda});
      }
    }
  }
  return cases;
}

// Structured inputs, against Eigen's solver.
std::vector<Case> structuredCases() {
  std::vector<Case> cases;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  auto add = [&cases](const Eigen::MatrixXd& A) {
    cases.push_back({A, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A, Eigen::EigenvaluesOnly).eigenvalues()});
  };
  for (int m = 1; m <= detail::kSmallSymmetricMax; ++m) {
    for (int rep = 0; rep < 20; ++rep) {
      Eigen::MatrixXd R(m, m);
      for (int i = 0; i < R.size(); ++i) R(i) = u(rng);
      add(R * R.transpose());                                    // a Gram matrix, as Lambda^-1
      add(Eigen::VectorXd::NullaryExpr(m, [&] { return u(rng); }).asDiagonal().toDenseMatrix());  // diagonal
      Eigen::MatrixXd T = Eigen::MatrixXd::Zero(m, m);           // already tridiagonal
      for (int i = 0; i < m; ++i) T(i, i) = u(rng);
      for (int i = 0; i + 1 < m; ++i) T(i, i + 1) = T(i + 1, i) = u(rng);
      add(T);
      Eigen::MatrixXd Z = R + R.transpose();                     // a zero row and column
      Z.row(m - 1).setZero();
      Z.col(m - 1).setZero();
      add(Z);
    }
  }
  return cases;
}

// The worst error over `cases`, relative to max |lambda| of each case.
double worstError(const Solver& solve, const std::vector<Case>& cases) {
  double worst = 0;
  for (const Case& c : cases) {
    const int m = static_cast<int>(c.A.rows());
    double out[detail::kSmallSymmetricMax];
    // The solver reads the lower triangle only: poison the upper one.
    Eigen::MatrixXd A = c.A;
    for (int j = 1; j < m; ++j)
      for (int i = 0; i < j; ++i) A(i, j) = std::numeric_limits<double>::quiet_NaN();
    if (!solve(A.data(), m, m, out)) return std::numeric_limits<double>::infinity();
    const double scale = std::max(c.expected.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
    for (int i = 0; i < m; ++i) {
      const double err = std::abs(out[i] - c.expected(i)) / scale;
      if (!(err <= worst)) worst = std::isnan(err) ? std::numeric_limits<double>::infinity() : std::max(worst, err);
    }
  }
  return worst;
}

const Solver kSolver = [](const double* A, int lda, int m, double* out) {
  return detail::smallSymmetricEigenvalues(A, lda, m, out);
};

TEST(SmallSymmetricEigenvalues, MatchClosedFormSpectraToRoundOff) {
  const double worst = worstError(kSolver, closedFormCases());
  EXPECT_LT(worst, 64 * std::numeric_limits<double>::epsilon()) << worst;
}

TEST(SmallSymmetricEigenvalues, MatchEigenOnStructuredInputs) {
  const double worst = worstError(kSolver, structuredCases());
  EXPECT_LT(worst, 64 * std::numeric_limits<double>::epsilon()) << worst;
}

TEST(SmallSymmetricEigenvalues, TheCheckerFailsNamedWrongSolvers) {
  const auto cases = closedFormCases();
  // The diagonal of A, sorted: what a solver that skipped the reduction would return.
  const Solver diagonal = [](const double* A, int lda, int m, double* out) {
    for (int i = 0; i < m; ++i) out[i] = A[i + i * lda];
    std::sort(out, out + m);
    return true;
  };
  EXPECT_GT(worstError(diagonal, cases), 1e-2);
  // A deflation that accepts an unconverged entry: the first diagonal entry in place of the
  // smallest eigenvalue.
  const Solver reduction_only = [](const double* A, int lda, int m, double* out) {
    detail::smallSymmetricEigenvalues(A, lda, m, out);
    out[0] = A[0];
    std::sort(out, out + m);
    return true;
  };
  EXPECT_GT(worstError(reduction_only, cases), 1e-2);
  // A solver good to 1e-10 relative only (a loose deflation test) is caught too.
  const Solver loose = [](const double* A, int lda, int m, double* out) {
    detail::smallSymmetricEigenvalues(A, lda, m, out);
    double scale = 0;
    for (int i = 0; i < m; ++i) scale = std::max(scale, std::abs(out[i]));
    out[0] += 1e-10 * scale;
    return true;
  };
  EXPECT_GT(worstError(loose, cases), 1e-11);
  // Reading the upper triangle (poisoned with NaN) is caught.
  const Solver upper = [](const double* A, int lda, int m, double* out) {
    Eigen::MatrixXd U = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>(A, m, m, Eigen::OuterStride<>(lda)).transpose();
    return detail::smallSymmetricEigenvalues(U.data(), m, m, out);
  };
  EXPECT_TRUE(std::isinf(worstError(upper, cases)));
}

TEST(SmallSymmetricEigenvalues, ALeadingDimensionLargerThanTheSize) {
  // A 3x3 block inside 6x6 storage, as the kernel's workspace holds Lambda^-1.
  Eigen::Matrix<double, 6, 6> storage = Eigen::Matrix<double, 6, 6>::Constant(1e300);
  Eigen::Matrix3d A;
  A << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  storage.topLeftCorner<3, 3>() = A;
  double out[6];
  ASSERT_TRUE(detail::smallSymmetricEigenvalues(storage.data(), 6, 3, out));
  const Eigen::Vector3d ref = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(A).eigenvalues();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out[i], ref(i), 1e-14);
  EXPECT_NEAR(out[0] + out[1] + out[2], 9.0, 1e-13);  // the trace
}

}  // namespace
}  // namespace opspace::test
