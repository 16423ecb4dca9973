#pragma once
// Internal: how the claims print their checks (the report's tables and evidence sentences).

#include <cstdio>
#include <string>

#include <opspace/studies/paper/claims.hpp>

namespace opspace::studies::paper::detail {

/// "3.1e-04" (worst residual / tolerance), "FAIL 12x" when it failed, "-" when nothing was judged.
inline std::string ratioText(const ClaimCheck& k) {
  if (k.evaluated == 0) return "-";
  char buf[48];
  if (k.pass())
    std::snprintf(buf, sizeof buf, "%.1e", k.worst_ratio);
  else
    std::snprintf(buf, sizeof buf, "FAIL %.3gx", k.worst_ratio);
  return buf;
}

/// "worst residual / tolerance: a 1e-03, b 2e-02; FAILED: c (12x at panda, random 3)".
inline std::string worstSummary(const ClaimResult& c) {
  std::string ok, bad;
  for (const auto& k : c.checks) {
    if (k.pass()) {
      ok += (ok.empty() ? "" : ", ") + k.name + " " + ratioText(k);
    } else {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.3g", k.worst_ratio);
      bad += (bad.empty() ? "" : "; ") + k.name + " (" +
             (k.evaluated == 0 ? std::string("no sample evaluated") : std::to_string(k.failed) + " of " +
                                 std::to_string(k.evaluated) + " samples, worst " + buf + "x tolerance at " + k.worst_at) +
             ")";
    }
  }
  std::string out = "worst residual / tolerance: " + (ok.empty() ? std::string("none holds") : ok);
  if (!bad.empty()) out += "; FAILED: " + bad;
  return out;
}

}  // namespace opspace::studies::paper::detail
