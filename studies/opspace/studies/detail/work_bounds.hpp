#pragma once
// What the work-bound checks of `study run` and `simulate` share (docs/reliability.md "Bounds on
// work"): a limit is a positive number no larger than the largest count the runners represent
// exactly, and figures in their messages are printed with three significant digits.

#include <iomanip>
#include <sstream>
#include <string>

#include <opspace/studies/usage_error.hpp>

namespace opspace::studies::detail {

/// Sample and tick counts are kept in 64-bit integers and compared in double: a limit above
/// 1e15 (below 2^53) could not be honoured exactly, so it is refused rather than trusted.
inline constexpr double kLargestWorkBound = 1e15;

/// `x` with three significant digits, as the bound messages print it.
inline std::string boundFigure(double x) {
  std::ostringstream s;
  s << std::setprecision(3) << x;
  return s.str();
}

/// Throws UsageError unless 1 <= value <= kLargestWorkBound (NaN fails too); `flag` names the
/// option ("--max-samples") the value came from.
inline void checkWorkBound(const std::string& flag, double value) {
  if (!(value >= 1) || !(value <= kLargestWorkBound))
    throw UsageError(flag + " must be a number in [1, 1e15], got " + boundFigure(value));
}

}  // namespace opspace::studies::detail
