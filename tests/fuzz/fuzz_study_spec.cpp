// libFuzzer target: the study spec parser and evaluator (docs/reliability.md "Fuzzing").
// Input: study spec TOML. A spec that parses is checked against its model (StudyEvaluator),
// against the work bounds, and its first three samples are evaluated; a row is never NaN.

#include <cmath>
#include <vector>

#include <opspace/studies/study_evaluator.hpp>
#include <opspace/studies/study_runner.hpp>
#include <opspace/studies/study_spec.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 1 << 16) return 0;
  const std::string path = opspace::fuzz::writeInput(data, size, ".toml");
  opspace::fuzz::expectOnlyOpspaceErrors("study spec", [&] {
    const opspace::studies::StudySpec spec = opspace::studies::parseStudySpec(path);
    opspace::studies::StudyEvaluator ev(spec);
    opspace::studies::checkStudyBounds(path, ev, {});
    std::vector<double> row;
    for (long i = 0; i < std::min(ev.total(), 3L); ++i) {
      try {
        ev.evaluate(i, row);
      } catch (const opspace::Error&) {
        throw;
      } catch (const std::runtime_error&) {
        continue;  // documented: a sample whose quantity is not finite is named, not written
      }
      for (double v : row)
        if (std::isnan(v)) opspace::fuzz::finding("a study row holds NaN");
    }
  });
  return 0;
}
