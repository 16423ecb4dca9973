#pragma once
// The kernel's dense algebra on raw column-major arrays (leading dimension = rows): from A, J,
// b, g and Jdot qdot to Lambda^-1, Lambda, Jbar, N^T, mu and p (eqs. 17, 21, 23, 24, 26).

namespace opspace::detail {

struct DenseAlgebraArgs {
  int n = 0, m = 0;
  double relative_tolerance = 1e-8;
  bool lambda_inv_only = false;  ///< stop after Lambda^-1 = J A^-1 J^T
  bool A_factored = false;       ///< L and inv_diag_L already hold A = L L^T (another point's pass)
  const double *A = nullptr, *J = nullptr, *b = nullptr, *g = nullptr, *Jdot_qdot = nullptr;  // inputs
  double *L = nullptr, *inv_diag_L = nullptr, *JT = nullptr, *X = nullptr;                      // scratch
  double *L_Lambda_inv = nullptr, *inv_diag_L_Lambda_inv = nullptr;
  double *Lambda_inv = nullptr, *Lambda = nullptr, *Jbar = nullptr, *N_T = nullptr, *mu = nullptr, *p = nullptr;  // outputs
};

enum class DenseAlgebraResult { Ok, Singular, MassMatrixNotPositiveDefinite };

DenseAlgebraResult denseAlgebra(const DenseAlgebraArgs& a);

}  // namespace opspace::detail
