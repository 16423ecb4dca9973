#include "small_symmetric_eigenvalues.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace opspace::detail {

namespace {

// Householder reduction of the symmetric a (m x m, column-major, full storage, lower triangle
// authoritative) to the tridiagonal (d, e): e[k] couples k and k+1. Column k's reflector
// H = 1 - tau v v^T maps a(k+1.., k) to (beta, 0, ..., 0); the trailing block is updated by the
// symmetric rank-two form A <- A - v w^T - w v^T, w = tau A v - (tau^2 / 2)(v^T A v) v.
void tridiagonalize(double (&a)[kSmallSymmetricMax][kSmallSymmetricMax], int m, double* d, double* e) {
  for (int k = 0; k + 2 < m; ++k) {
    double* col = a[k];
    d[k] = col[k];
    double tail2 = 0;
    for (int i = k + 2; i < m; ++i) tail2 += col[i] * col[i];
    const double x0 = col[k + 1];
    if (tail2 == 0) {  // already tridiagonal in this column
      e[k] = x0;
      continue;
    }
    const double norm = std::sqrt(x0 * x0 + tail2);
    const double beta = x0 >= 0 ? -norm : norm;  // the sign that avoids cancellation in v0
    double v[kSmallSymmetricMax];
    v[k + 1] = x0 - beta;
    for (int i = k + 2; i < m; ++i) v[i] = col[i];
    const double tau = 2.0 / (v[k + 1] * v[k + 1] + tail2);
    double w[kSmallSymmetricMax];
    double vAv = 0;
    for (int i = k + 1; i < m; ++i) {
      double s = 0;
      for (int j = k + 1; j < i; ++j) s += a[j][i] * v[j];  // lower triangle: a(i, j), j < i
      for (int j = i; j < m; ++j) s += a[i][j] * v[j];      // a(j, i), j >= i
      w[i] = tau * s;
      vAv += w[i] * v[i];
    }
    const double half = 0.5 * tau * vAv;
    for (int i = k + 1; i < m; ++i) w[i] -= half * v[i];
    for (int j = k + 1; j < m; ++j)
      for (int i = j; i < m; ++i) a[j][i] -= v[i] * w[j] + w[i] * v[j];
    e[k] = beta;
  }
  if (m >= 2) {
    d[m - 2] = a[m - 2][m - 2];
    e[m - 2] = a[m - 2][m - 1];
  }
  d[m - 1] = a[m - 1][m - 1];
}

}  // namespace

bool smallSymmetricEigenvalues(const double* A, int lda, int m, double* out) {
  // Scaled by a power of two near 1 / max|A_ij| (exact), so that neither the squares of the
  // tridiagonal's couplings nor the shift's root overflow or underflow: without it, entries
  // beyond about 1e154 gave Inf and entries below about 1e-138 stalled the deflation test.
  double largest = 0;
  for (int j = 0; j < m; ++j)
    for (int i = j; i < m; ++i) largest = std::max(largest, std::abs(A[i + j * lda]));
  if (!std::isfinite(largest)) return false;  // NaN or Inf entries (a NaN also fails every compare below)
  for (int j = 0; j < m; ++j)
    for (int i = j; i < m; ++i)
      if (std::isnan(A[i + j * lda])) return false;
  if (largest == 0) {
    for (int i = 0; i < m; ++i) out[i] = 0;
    return true;
  }
  const int exponent = std::ilogb(largest);
  double a[kSmallSymmetricMax][kSmallSymmetricMax];  // a[j][i] = A(i, j), lower triangle
  for (int j = 0; j < m; ++j)
    for (int i = j; i < m; ++i) a[j][i] = std::scalbn(A[i + j * lda], -exponent);
  double* d = out;
  double e[kSmallSymmetricMax] = {};
  tridiagonalize(a, m, d, e);

  // Root-free QL on the squared couplings e2: the shift and the chase need e only squared
  // except for the shift's one square root, so each rotation costs two divisions and no root.
  constexpr double kEps2 = std::numeric_limits<double>::epsilon() * std::numeric_limits<double>::epsilon();
  double e2[kSmallSymmetricMax] = {};
  for (int i = 0; i + 1 < m; ++i) e2[i] = e[i] * e[i];
  int l = 0, sweeps = 0;
  bool converged = true;
  while (l < m - 1) {
    // The block l..u ends at the first negligible coupling below l.
    int u = l;
    for (; u < m - 1; ++u) {
      const double t = std::abs(d[u]) + std::abs(d[u + 1]);
      if (e2[u] <= kEps2 * t * t) break;
    }
    if (u < m - 1) e2[u] = 0;
    if (u == l) {  // d[l] has converged
      ++l;
      continue;
    }
    if (u == l + 1) {  // an isolated 2x2 block: its eigenvalues in closed form
      const double p = d[l], q = d[l + 1], b2 = e2[l];
      const double mid = 0.5 * (p + q), half = 0.5 * (p - q);
      const double r = std::sqrt(half * half + b2);
      const double big = mid >= 0 ? mid + r : mid - r;             // no cancellation
      d[l] = big;
      d[l + 1] = big != 0 ? (p * q - b2) / big : 0.0;              // the product is the determinant
      e2[l] = 0;
      l += 2;
      continue;
    }
    if (++sweeps > 30 * m) {
      converged = false;
      break;
    }
    // Wilkinson's shift: the eigenvalue of the top 2x2 nearer d[l].
    const double rte = std::sqrt(e2[l]);
    const double t = (d[l + 1] - d[l]) / (2 * rte);
    const double sigma = d[l] - rte / (t + std::copysign(std::sqrt(t * t + 1), t));
    // One implicit QL sweep, bottom to top, in the root-free form.
    double c = 1, s = 0, gamma = d[u] - sigma, p = gamma * gamma;
    for (int i = u - 1; i >= l; --i) {
      const double bb = e2[i], r = p + bb;
      if (i != u - 1) e2[i + 1] = s * r;
      // gamma^2 / c = gamma^2 r / p: the two reciprocals are independent of each other, so
      // the chain from one rotation to the next holds one division, not two.
      const double c_old = c, inv_r = 1.0 / r, inv_p = 1.0 / p;
      c = p * inv_r;
      s = bb * inv_r;
      const double gamma_old = gamma, alpha = d[i];
      gamma = c * (alpha - sigma) - s * gamma_old;
      d[i + 1] = gamma_old + (alpha - gamma);
      p = c != 0 ? gamma * gamma * r * inv_p : c_old * bb;
    }
    e2[l] = s * p;
    d[l] = sigma + gamma;
  }
  for (int i = 0; i < m; ++i) d[i] = std::scalbn(d[i], exponent);
  std::sort(d, d + m);
  return converged;
}

}  // namespace opspace::detail
