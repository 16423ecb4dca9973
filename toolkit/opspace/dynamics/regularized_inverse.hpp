#pragma once
// One vocabulary for the regularised inverse of a symmetric positive semi-definite matrix M,
// eigenvalue by eigenvalue, used wherever opspace inverts one: Lambda^-1 in the
// operational-space model (OperationalSpaceOptions::inverse), Lambda_{i|p}^-1 of a task
// hierarchy level (HierarchyLevel::inverse), and the usual fixes the singularity controller is
// compared with (naive = exact, dls = damp, truncation = truncate). With l_max the scale the
// caller states (the largest eigenvalue of M, or of the level's unprojected J A^-1 J^T):
//   exact      1/l. Where M is rank deficient there is no inverse: the operational-space model
//              reports `singular` and leaves Lambda empty; a hierarchy level inverts anyway
//              (the naive inverse, kept for comparisons).
//   truncate   1/l above parameter * l_max, 0 below: the pseudo-inverse on the regular part
//              (parameter 0: the caller's rank tolerance).
//   damp       l / (l^2 + rho^2) with rho = parameter * l_max: damped least squares
//              (parameter > 0).

#include <string>

namespace opspace {

struct RegularizedInverse {
  enum class Method { Exact, Truncate, Damp };
  Method method = Method::Exact;
  double parameter = 0.0;

  static RegularizedInverse exact() { return {Method::Exact, 0.0}; }
  static RegularizedInverse truncate(double relative_threshold = 0.0) { return {Method::Truncate, relative_threshold}; }
  static RegularizedInverse damp(double relative_rho = 1e-3) { return {Method::Damp, relative_rho}; }

  /// "exact", "truncate", "truncate:1e-6", "damp" (rho 1e-3) or "damp:1e-2"; "report" is read as
  /// "exact" (the operational-space model reports the singularity). Throws BadInput naming the text.
  static RegularizedInverse parse(const std::string& text);
  /// "exact", "truncate", "truncate:1e-06", "damp:0.001": the parameter in the shortest text that
  /// parses back to the same double.
  std::string describe() const;
  /// Throws BadInput naming `where` for a negative or non-finite parameter, or damp without a
  /// positive one.
  void validate(const std::string& where) const;
  /// The inverse of one eigenvalue l of M, given the scale l_max and the caller's rank tolerance
  /// (relative; used by truncate when parameter is 0).
  double invert(double l, double l_max, double rank_tolerance) const;

  bool operator==(const RegularizedInverse& o) const { return method == o.method && parameter == o.parameter; }
};

const char* toString(RegularizedInverse::Method method);

}  // namespace opspace
