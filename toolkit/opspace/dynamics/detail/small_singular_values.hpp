#pragma once
// The singular values of a short, wide matrix (m <= 6 rows, any n >= m columns: a task
// Jacobian), values only, with no heap storage: the studies' sigma_min and sigma_max of J
// (issue #21), where Eigen's JacobiSVD with its full U took most of a sample. Householder QR of
// J^T (n x m) to the triangular R, sigma(J) = sigma(R), then one-sided (Hestenes) Jacobi on
// the columns of R^T. As accurate as a two-sided Jacobi SVD: each sigma_i is within
// O(eps) sigma_max of the exact one (and small sigma_i are not squared, as an eigensolver of
// J J^T would square them). test_opspace SmallSingularValues.* checks it against spectra built
// in closed form and against Eigen.

namespace opspace::detail {

inline constexpr int kSmallSingularRowsMax = 6;
inline constexpr int kSmallSingularColsMax = 64;

/// The singular values of the m x n matrix at `J` (column-major, leading dimension `ldj`),
/// descending, into `out[0..m)`. Requires 1 <= m <= 6 and m <= n <= 64. Returns false when
/// the 60 sweeps did not converge or an entry is not finite; the tests, rank-deficient J included
/// (zero, repeated and 1e-9-scaled rows), never saw the former.
bool smallSingularValues(const double* J, int ldj, int m, int n, double* out);

}  // namespace opspace::detail
