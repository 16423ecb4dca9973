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
  constexpr double kEps2 = std::numeric_limits<double>::epsilon() * std::numeric_limits<double>::epsilon();
  // The pairs in round-robin order: each round is m/2 disjoint pairs, whose rotations do not
  // depend on each other, so the processor overlaps their divisions and roots (about 15 % faster
  // than the row-cyclic order, by measurement, at the same sweeps).
  const int players = m + (m & 1);  // with a bye when m is odd
  bool converged = false;
  for (int sweep = 0; sweep < 60 && !converged; ++sweep) {
    converged = true;
    int ring[kSmallSingularRowsMax + 1];
    for (int i = 0; i < players; ++i) ring[i] = i;
    for (int round = 0; round + 1 < players; ++round) {
      for (int k = 0; k < players / 2; ++k) {
        const int p = ring[k], q = ring[players - 1 - k];
        if (p >= m || q >= m) continue;  // the bye
        double gamma = 0;
        for (int t = 0; t < m; ++t) gamma += G[p][t] * G[q][t];
        if (gamma * gamma <= kEps2 * norm2[p] * norm2[q]) continue;  // orthogonal to working precision
        converged = false;
        const double zeta = (norm2[q] - norm2[p]) / (2 * gamma);
        const double t = std::copysign(1.0, zeta) / (std::abs(zeta) + std::sqrt(1 + zeta * zeta));
        const double c = 1 / std::sqrt(1 + t * t), s = c * t;
        for (int u = 0; u < m; ++u) {
          const double a = G[p][u], b = G[q][u];
          G[p][u] = c * a - s * b;
          G[q][u] = s * a + c * b;
        }
        norm2[p] -= t * gamma;
        norm2[q] += t * gamma;
      }
      // Next round: every player but the first moves one place round the ring.
      const int last = ring[players - 1];
      for (int i = players - 1; i > 1; --i) ring[i] = ring[i - 1];
      ring[1] = last;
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
