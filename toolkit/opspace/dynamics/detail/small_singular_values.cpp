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
  // they are orthogonal to working precision; then sigma_i = |g_i|.
  double G[kSmallSingularRowsMax][kSmallSingularRowsMax];
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) G[i][j] = j >= i ? C[j][i] : 0.0;
  // The squared norms are computed afresh for every pair: carried through the rotations
  // (a' = a - t gamma) they drift below zero on a rank-deficient J (a zero or repeated row), and
  // the orthogonality test can then never pass. A column below eps^2 |R|_F^2 is negligible: it
  // takes part in no rotation.
  double frob2 = 0;
  for (int i = 0; i < m; ++i)
    for (int k = 0; k < m; ++k) frob2 += G[i][k] * G[i][k];
  constexpr double kEps2 = std::numeric_limits<double>::epsilon() * std::numeric_limits<double>::epsilon();
  const double negligible = kEps2 * frob2;
  // The pairs in round-robin order: each round is m/2 disjoint pairs, whose rotations do not
  // depend on each other, so the processor overlaps their divisions and roots.
  const int players = m + (m & 1);  // with a bye when m is odd
  bool converged = frob2 == 0;
  for (int sweep = 0; sweep < 60 && !converged; ++sweep) {
    converged = true;
    int ring[kSmallSingularRowsMax + 1];
    for (int i = 0; i < players; ++i) ring[i] = i;
    for (int round = 0; round + 1 < players; ++round) {
      for (int k = 0; k < players / 2; ++k) {
        const int p = ring[k], q = ring[players - 1 - k];
        if (p >= m || q >= m) continue;  // the bye
        double a = 0, b = 0, gamma = 0;
        for (int t = 0; t < m; ++t) {
          a += G[p][t] * G[p][t];
          b += G[q][t] * G[q][t];
          gamma += G[p][t] * G[q][t];
        }
        if (std::min(a, b) <= negligible) continue;
        if (gamma * gamma <= kEps2 * a * b) continue;  // orthogonal to working precision
        converged = false;
        const double zeta = (b - a) / (2 * gamma);
        const double t = std::copysign(1.0, zeta) / (std::abs(zeta) + std::sqrt(1 + zeta * zeta));
        const double c = 1 / std::sqrt(1 + t * t), s = c * t;
        for (int u = 0; u < m; ++u) {
          const double x = G[p][u], y = G[q][u];
          G[p][u] = c * x - s * y;
          G[q][u] = s * x + c * y;
        }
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
