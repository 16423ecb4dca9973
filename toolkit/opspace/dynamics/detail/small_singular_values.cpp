#include "small_singular_values.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace opspace::detail {

bool smallSingularValues(const double* J, int ldj, int m, int n, double* out) {
  // C[c] is column c of J^T (row c of J), n long.
  double C[kSmallSingularRowsMax][kSmallSingularColsMax];
  for (int c = 0; c < m; ++c)
    for (int k = 0; k < n; ++k) {
      C[c][k] = J[c + k * ldj];
      if (!std::isfinite(C[c][k])) return false;
    }
  // Householder QR of J^T: C becomes R in its leading m x m block (R(i, j) = C[j][i], i <= j).
  for (int c = 0; c < m; ++c) {
    const double x0 = C[c][c];
    double tail2 = 0;
    for (int k = c + 1; k < n; ++k) tail2 += C[c][k] * C[c][k];
    if (tail2 == 0) continue;
    const double norm = std::sqrt(x0 * x0 + tail2);
    const double beta = x0 >= 0 ? -norm : norm;
    double v[kSmallSingularColsMax];
    v[c] = x0 - beta;
    for (int k = c + 1; k < n; ++k) v[k] = C[c][k];
    const double tau = 2.0 / (v[c] * v[c] + tail2);
    C[c][c] = beta;
    for (int d = c + 1; d < m; ++d) {
      double s = 0;
      for (int k = c; k < n; ++k) s += v[k] * C[d][k];
      s *= tau;
      for (int k = c; k < n; ++k) C[d][k] -= s * v[k];
    }
  }
  // One-sided Jacobi on the columns g_i of R^T (g_i = row i of R, m long): rotate pairs until
  // they are orthogonal to working precision; then sigma_i = |g_i|. The squared norms are
  // carried through each rotation (a' = a - t gamma, b' = b + t gamma) and recomputed at the end.
  double G[kSmallSingularRowsMax][kSmallSingularRowsMax];
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) G[i][j] = j >= i ? C[j][i] : 0.0;
  double norm2[kSmallSingularRowsMax];
  for (int i = 0; i < m; ++i) {
    double s = 0;
    for (int k = 0; k < m; ++k) s += G[i][k] * G[i][k];
    norm2[i] = s;
  }
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  bool converged = false;
  for (int sweep = 0; sweep < 60 && !converged; ++sweep) {
    converged = true;
    for (int p = 0; p + 1 < m; ++p)
      for (int q = p + 1; q < m; ++q) {
        double gamma = 0;
        for (int k = 0; k < m; ++k) gamma += G[p][k] * G[q][k];
        if (std::abs(gamma) <= kEps * std::sqrt(norm2[p] * norm2[q])) continue;
        converged = false;
        const double zeta = (norm2[q] - norm2[p]) / (2 * gamma);
        const double t = std::copysign(1.0, zeta) / (std::abs(zeta) + std::sqrt(1 + zeta * zeta));
        const double c = 1 / std::sqrt(1 + t * t), s = c * t;
        for (int k = 0; k < m; ++k) {
          const double a = G[p][k], b = G[q][k];
          G[p][k] = c * a - s * b;
          G[q][k] = s * a + c * b;
        }
        norm2[p] -= t * gamma;
        norm2[q] += t * gamma;
      }
  }
  for (int i = 0; i < m; ++i) {
    double s = 0;
    for (int k = 0; k < m; ++k) s += G[i][k] * G[i][k];
    out[i] = std::sqrt(s);
  }
  std::sort(out, out + m, std::greater<double>());
  return converged;
}

}  // namespace opspace::detail
