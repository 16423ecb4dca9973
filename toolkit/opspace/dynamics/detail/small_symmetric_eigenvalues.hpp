#pragma once
// The eigenvalues of a small symmetric matrix (m <= 6), values only, with no heap storage: the
// report's spectrum of Lambda^-1 (issue #21). Householder reduction to tridiagonal form, then
// the root-free implicit QL iteration with Wilkinson's shift (Pal, Walker and Kahan; Parlett,
// "The Symmetric Eigenvalue Problem", section 8.15), closing each isolated 2x2 block in closed
// form. Backward stable: every eigenvalue is within a few eps * max|lambda| of the exact one,
// as Eigen's SelfAdjointEigenSolver, at about 0.6 of its time for m = 6 (bench_kernel
// BM_SymmetricEigenvalues). test_opspace SmallSymmetricEigenvalues.* checks it against Eigen and
// against spectra built in closed form.

namespace opspace::detail {

inline constexpr int kSmallSymmetricMax = 6;

/// The eigenvalues of the symmetric m x m matrix at `A` (column-major, leading dimension
/// `lda`; only the lower triangle is read), ascending, into `out[0..m)`. 1 <= m <= 6.
/// Returns false for a NaN or infinite entry, and when the iteration did not converge in 30 m
/// sweeps (not seen in the tests, whose spectra span 1e-300 to 1e300 and cond 1e16); the values
/// are then not to be used.
bool smallSymmetricEigenvalues(const double* A, int lda, int m, double* out);

}  // namespace opspace::detail
