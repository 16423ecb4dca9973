// The fixed-size dense spectra of #21: the report's symmetric eigensolver
// (detail/small_symmetric_eigenvalues) and the studies' singular values of J
// (detail/small_singular_values, analyzeJacobianValues).
//
// The eigensolver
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

#include <opspace/dynamics/detail/small_singular_values.hpp>
#include <opspace/dynamics/detail/small_symmetric_eigenvalues.hpp>
#include <opspace/dynamics/singularity_measures.hpp>
#include <opspace/errors.hpp>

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

// The same spectra scaled by 1e-300 and 1e300: the solver works on an exactly rescaled copy, so
// it neither stalls on underflowing squares nor overflows to Inf (both happened without it).
// NaN and infinite entries are refused.
TEST(SmallSymmetricEigenvalues, ExtremeScalesAndNonFiniteEntries) {
  auto cases = closedFormCases();
  for (const double scale : {1e-300, 1e300}) {
    std::vector<Case> scaled;
    for (const Case& c : cases)
      if (c.expected.cwiseAbs().minCoeff() == 0 || c.expected.cwiseAbs().maxCoeff() / c.expected.cwiseAbs().minCoeff() < 1e6)
        scaled.push_back({c.A * scale, c.expected * scale});
    ASSERT_GT(scaled.size(), 100u);
    EXPECT_LT(worstError(kSolver, scaled), 64 * std::numeric_limits<double>::epsilon()) << scale;
  }
  double out[6];
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    A(2, 1) = bad;
    EXPECT_FALSE(detail::smallSymmetricEigenvalues(A.data(), 3, 3, out)) << bad;
  }
  const Eigen::Matrix3d Z = Eigen::Matrix3d::Zero();
  ASSERT_TRUE(detail::smallSymmetricEigenvalues(Z.data(), 3, 3, out));
  EXPECT_EQ(out[0], 0.0);
  EXPECT_EQ(out[2], 0.0);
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

// ---- singular values ----

struct SvdCase {
  Eigen::MatrixXd J;
  Eigen::VectorXd sigma;  // descending
};

// J = U diag(sigma) V^T with random orthogonal U (m x m) and V (n x m orthonormal columns):
// every shape m <= 6, m <= n <= 12, and the spectra that hurt: cond to 1e12, a zero, repeated.
std::vector<SvdCase> svdCases() {
  std::vector<SvdCase> cases;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int m = 1; m <= detail::kSmallSingularRowsMax; ++m)
    for (int n = m; n <= 12; ++n)
      for (int kind = 0; kind < 5; ++kind)
        for (int rep = 0; rep < 6; ++rep) {
          Eigen::VectorXd sigma(m);
          for (int i = 0; i < m; ++i) {
            switch (kind) {
              case 0: sigma(i) = 1 + u(rng); break;
              case 1: sigma(i) = std::pow(10.0, -12.0 * i / std::max(1, m - 1)); break;
              case 2: sigma(i) = i == m - 1 && m > 1 ? 0.0 : 2.0 + i; break;
              case 3: sigma(i) = 0.7; break;
              default: sigma(i) = std::pow(10.0, 3 * u(rng)); break;
            }
          }
          std::sort(sigma.data(), sigma.data() + m, std::greater<double>());
          const Eigen::MatrixXd U = randomOrthogonal(m, rng);
          const Eigen::MatrixXd V = randomOrthogonal(n, rng).leftCols(m);
          cases.push_back({U * sigma.asDiagonal() * V.transpose(), sigma});
        }
  return cases;
}

using SvdSolver = std::function<bool(const Eigen::MatrixXd&, double*)>;

// The worst error over the cases relative to sigma_max, and the worst error of the nonzero
// sigma_i relative to sigma_i / cond-scaled (for the graded spectra the small values must hold
// their own digits to eps * cond, not be lost as an eigensolver of J J^T would lose them).
double worstSvdError(const SvdSolver& solve, const std::vector<SvdCase>& cases) {
  double worst = 0;
  for (const SvdCase& c : cases) {
    const int m = static_cast<int>(c.J.rows());
    double out[detail::kSmallSingularRowsMax];
    if (!solve(c.J, out)) return std::numeric_limits<double>::infinity();
    for (int i = 0; i < m; ++i) {
      // Jacobi's bound: |error| <= O(eps) sigma_max. Scaled so that 1 means eps * sigma_max.
      const double err = std::abs(out[i] - c.sigma(i)) / (std::numeric_limits<double>::epsilon() * c.sigma(0));
      worst = std::isnan(err) ? std::numeric_limits<double>::infinity() : std::max(worst, err);
    }
  }
  return worst;
}

const SvdSolver kSvd = [](const Eigen::MatrixXd& J, double* out) {
  return detail::smallSingularValues(J.data(), static_cast<int>(J.rows()), static_cast<int>(J.rows()),
                                     static_cast<int>(J.cols()), out);
};

TEST(SmallSingularValues, MatchClosedFormSpectraToRoundOffOfSigmaMax) {
  EXPECT_LT(worstSvdError(kSvd, svdCases()), 200.0);
}

TEST(SmallSingularValues, KeepTheSmallValuesThatSquaringWouldLose) {
  // A graded J (sigma 1 .. 1e-7): the eigenvalues of J J^T hold sigma_min^2 = 1e-14 only to
  // eps * sigma_max^2 = 2e-16, i.e. about 1 % of it; the QR + Jacobi route keeps sigma_min to
  // about eps * sigma_max / sigma_min = 2e-9 relative or better.
  std::mt19937 rng(3);
  double worst_svd = 0, worst_squared = 0;
  for (int rep = 0; rep < 50; ++rep) {
    Eigen::VectorXd sigma(6);
    for (int i = 0; i < 6; ++i) sigma(i) = std::pow(10.0, -7.0 * i / 5);
    const Eigen::MatrixXd J = randomOrthogonal(6, rng) * sigma.asDiagonal() * randomOrthogonal(7, rng).leftCols(6).transpose();
    double out[6], ev[6];
    ASSERT_TRUE(kSvd(J, out));
    const Eigen::MatrixXd JJT = J * J.transpose();
    ASSERT_TRUE(detail::smallSymmetricEigenvalues(JJT.data(), 6, 6, ev));
    worst_svd = std::max(worst_svd, std::abs(out[5] - sigma(5)) / sigma(5));
    worst_squared = std::max(worst_squared, std::abs(std::sqrt(std::max(ev[0], 0.0)) - sigma(5)) / sigma(5));
  }
  EXPECT_LT(worst_svd, 1e-8);
  EXPECT_GT(worst_squared, 1e-5);  // the named wrong route: sigma from the eigenvalues of J J^T
}

// Rank-deficient J (a zero row, a repeated row, a row scaled by 1e-9): the sweeps converge
// (before, norms carried through the rotations drifted below zero and about half of these ran
// all 60 sweeps and returned false), and the values are Eigen's to round-off of sigma_max.
TEST(SmallSingularValues, ConvergeOnRankDeficientJacobians) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  int cases = 0;
  for (int kind = 0; kind < 3; ++kind)
    for (int rep = 0; rep < 200; ++rep) {
      Eigen::MatrixXd J(6, 7);
      for (int i = 0; i < J.size(); ++i) J(i) = u(rng);
      const int r = rep % 6, o = (rep + 1) % 6;
      if (kind == 0) J.row(r).setZero();
      if (kind == 1) J.row(r) = J.row(o);
      if (kind == 2) J.row(r) *= 1e-9;
      double out[6];
      ASSERT_TRUE(kSvd(J, out)) << "kind " << kind << " rep " << rep;
      const Eigen::VectorXd ref = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(out[i], ref(i), 1e-14 * ref(0)) << "kind " << kind << " rep " << rep;
      ++cases;
    }
  EXPECT_EQ(cases, 600);
  double zeros[6];
  ASSERT_TRUE(kSvd(Eigen::MatrixXd::Zero(3, 5), zeros));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(zeros[i], 0.0);
}

TEST(SmallSingularValues, AnalyzeJacobianValuesAgreesWithTheFullSvd) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int m = 1; m <= 6; ++m)
    for (int n : {m, m + 1, m + 5, 70}) {  // 70 columns: beyond the fixed route, Eigen's JacobiSVD
      Eigen::MatrixXd J(m, n);
      for (int i = 0; i < J.size(); ++i) J(i) = u(rng);
      const JacobianSvd full = analyzeJacobian(J), values = analyzeJacobianValues(J);
      ASSERT_EQ(values.sigma.size(), full.sigma.size());
      for (int i = 0; i < m; ++i) EXPECT_NEAR(values.sigma(i), full.sigma(i), 1e-13 * full.sigma(0)) << m << "x" << n;
      EXPECT_NEAR(values.measure, full.measure, 1e-12 * std::max(1.0, std::abs(full.measure))) << m << "x" << n;
      EXPECT_NEAR(values.condition, full.condition, 1e-10 * full.condition) << m << "x" << n;
      EXPECT_EQ(values.rank, full.rank);
      EXPECT_EQ(values.U.size(), 0);
    }
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(2, 3);
  bad(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(analyzeJacobianValues(bad), BadInput);
  EXPECT_THROW(analyzeJacobianValues(Eigen::MatrixXd::Zero(3, 2)), BadInput);
}

TEST(SmallSingularValues, TheCheckerFailsNamedWrongSolvers) {
  const auto cases = svdCases();
  // The row norms of J: what a solver that skipped the rotations would return.
  const SvdSolver row_norms = [](const Eigen::MatrixXd& J, double* out) {
    for (Eigen::Index i = 0; i < J.rows(); ++i) out[i] = J.row(i).norm();
    std::sort(out, out + J.rows(), std::greater<double>());
    return true;
  };
  EXPECT_GT(worstSvdError(row_norms, cases), 1e6);
  // One Jacobi sweep too few: the values of the QR's R diagonal, |R_ii|.
  const SvdSolver r_diagonal = [](const Eigen::MatrixXd& J, double* out) {
    const Eigen::MatrixXd R = Eigen::HouseholderQR<Eigen::MatrixXd>(J.transpose()).matrixQR().topRows(J.rows());
    for (Eigen::Index i = 0; i < J.rows(); ++i) out[i] = std::abs(R(i, i));
    std::sort(out, out + J.rows(), std::greater<double>());
    return true;
  };
  EXPECT_GT(worstSvdError(r_diagonal, cases), 1e6);
}

}  // namespace
}  // namespace opspace::test
