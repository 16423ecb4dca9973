// The kernel's dense algebra: plain loops on column-major storage, every inner loop down a
// contiguous column; the sizes are template arguments where the dispatch below knows them
// (n <= 8, m = 3 or 6), so the compiler unrolls them. Measured against Eigen's LLT and
// triangular solves on the workspace's run-time-sized matrices in docs/kernel.md.
#include <opspace/dynamics/detail/kernel_dense_algebra.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace opspace::detail {

namespace {

template <int NC>
inline int size(int run_time) {
  return NC > 0 ? NC : run_time;
}

// In-place Cholesky of the n x n matrix a (lower part used and overwritten by L), with the
// reciprocals of L's diagonal in inv_diag. Returns false when a pivot is not positive;
// `min_pivot` receives the smallest L_jj^2.
template <int NC>
bool choleskyInPlace(double* a, int n_rt, double* inv_diag, double& min_pivot) {
  const int n = size<NC>(n_rt);
  min_pivot = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j) {
    double* cj = a + j * n;
    const double d = cj[j];
    if (!(d > 0)) {
      min_pivot = 0;
      return false;
    }
    min_pivot = std::min(min_pivot, d);
    const double l = std::sqrt(d), inv = 1.0 / l;
    cj[j] = l;
    inv_diag[j] = inv;
    for (int i = j + 1; i < n; ++i) cj[i] *= inv;
    for (int k = j + 1; k < n; ++k) {  // trailing update of column k, rows k..n-1
      double* ck = a + k * n;
      const double f = cj[k];
      for (int i = k; i < n; ++i) ck[i] -= cj[i] * f;
    }
  }
  return true;
}

// X := L^-1 X for the n x m matrix X (forward substitution; the columns are independent and
// interleaved, so their dependency chains overlap).
template <int NC, int MC>
void forwardSolve(const double* L, const double* inv_diag, int n_rt, double* X, int m_rt) {
  const int n = size<NC>(n_rt), m = size<MC>(m_rt);
  for (int j = 0; j < n; ++j) {
    const double* lj = L + j * n;
    for (int c = 0; c < m; ++c) {
      double* x = X + c * n;
      const double v = x[j] * inv_diag[j];
      x[j] = v;
      for (int i = j + 1; i < n; ++i) x[i] -= lj[i] * v;
    }
  }
}

// X := L^-T X (back substitution).
template <int NC, int MC>
void backSolve(const double* L, const double* inv_diag, int n_rt, double* X, int m_rt) {
  const int n = size<NC>(n_rt), m = size<MC>(m_rt);
  for (int j = n - 1; j >= 0; --j) {
    const double* lj = L + j * n;
    for (int c = 0; c < m; ++c) {
      double* x = X + c * n;
      double v = x[j];
      for (int i = j + 1; i < n; ++i) v -= lj[i] * x[i];
      x[j] = v * inv_diag[j];
    }
  }
}

template <int NC, int MC>
DenseAlgebraResult solve(const DenseAlgebraArgs& a) {
  const int n = size<NC>(a.n), m = size<MC>(a.m);
  double* L = a.L;
  double* X = a.X;
  double* JT = a.JT;
  double min_pivot = 0;
  if (!a.A_factored) {
    for (int i = 0; i < n * n; ++i) L[i] = a.A[i];
    if (!choleskyInPlace<NC>(L, n, a.inv_diag_L, min_pivot)) return DenseAlgebraResult::MassMatrixNotPositiveDefinite;
  }
  for (int r = 0; r < m; ++r)
    for (int i = 0; i < n; ++i) JT[r * n + i] = X[r * n + i] = a.J[i * m + r];
  forwardSolve<NC, MC>(L, a.inv_diag_L, n, X, m);  // X = L^-1 J^T
  // eq. (17): Lambda^-1 = X^T X.
  double dmax = 0;
  for (int c = 0; c < m; ++c)
    for (int r = c; r < m; ++r) {
      const double* xr = X + r * n;
      const double* xc = X + c * n;
      double v = 0;
      for (int i = 0; i < n; ++i) v += xr[i] * xc[i];
      a.Lambda_inv[c * m + r] = v;
      a.Lambda_inv[r * m + c] = v;
    }
  if (a.lambda_inv_only) return DenseAlgebraResult::Ok;
  for (int r = 0; r < m; ++r) dmax = std::max(dmax, a.Lambda_inv[r * m + r]);
  double* LL = a.L_Lambda_inv;
  for (int i = 0; i < m * m; ++i) LL[i] = a.Lambda_inv[i];
  const bool ok = choleskyInPlace<MC>(LL, m, a.inv_diag_L_Lambda_inv, min_pivot);
  if (!ok || !(min_pivot > a.relative_tolerance * dmax)) return DenseAlgebraResult::Singular;
  // Lambda = L_Li^-T L_Li^-1.
  double* Lambda = a.Lambda;
  for (int c = 0; c < m; ++c)
    for (int r = 0; r < m; ++r) Lambda[c * m + r] = r == c ? 1.0 : 0.0;
  forwardSolve<MC, MC>(LL, a.inv_diag_L_Lambda_inv, m, Lambda, m);
  backSolve<MC, MC>(LL, a.inv_diag_L_Lambda_inv, m, Lambda, m);
  // eq. (21): Jbar = L^-T (X Lambda) = A^-1 J^T Lambda.
  double* Jbar = a.Jbar;
  for (int c = 0; c < m; ++c) {
    double* y = Jbar + c * n;
    for (int i = 0; i < n; ++i) y[i] = 0;
    for (int r = 0; r < m; ++r) {
      const double f = Lambda[c * m + r];
      const double* x = X + r * n;
      for (int i = 0; i < n; ++i) y[i] += x[i] * f;
    }
  }
  backSolve<NC, MC>(L, a.inv_diag_L, n, Jbar, m);
  // eq. (26): N^T = I - J^T Jbar^T, column k = e_k - sum_r Jbar(k, r) J^T(:, r).
  for (int k = 0; k < n; ++k) {
    double* col = a.N_T + k * n;
    for (int i = 0; i < n; ++i) col[i] = 0;
    col[k] = 1;
    for (int r = 0; r < m; ++r) {
      const double f = Jbar[r * n + k];
      const double* jt = JT + r * n;
      for (int i = 0; i < n; ++i) col[i] -= jt[i] * f;
    }
  }
  // eq. (24) p = Jbar^T g and eq. (23) mu = Jbar^T b - Lambda Jdot qdot.
  for (int r = 0; r < m; ++r) {
    const double* jb = Jbar + r * n;
    double pg = 0, pb = 0;
    for (int i = 0; i < n; ++i) pg += jb[i] * a.g[i], pb += jb[i] * a.b[i];
    for (int c = 0; c < m; ++c) pb -= Lambda[c * m + r] * a.Jdot_qdot[c];
    a.p[r] = pg;
    a.mu[r] = pb;
  }
  return DenseAlgebraResult::Ok;
}

template <int NC>
DenseAlgebraResult solveForTask(const DenseAlgebraArgs& a) {
  switch (a.m) {
    case 3: return solve<NC, 3>(a);
    case 6: return solve<NC, 6>(a);
    default: return solve<NC, 0>(a);
  }
}

}  // namespace

DenseAlgebraResult denseAlgebra(const DenseAlgebraArgs& a) {
  switch (a.n) {
    case 2: return solveForTask<2>(a);
    case 3: return solveForTask<3>(a);
    case 4: return solveForTask<4>(a);
    case 5: return solveForTask<5>(a);
    case 6: return solveForTask<6>(a);
    case 7: return solveForTask<7>(a);
    case 8: return solveForTask<8>(a);
    default: return solveForTask<0>(a);
  }
}

}  // namespace opspace::detail
