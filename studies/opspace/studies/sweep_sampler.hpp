#pragma once
// The configurations of a sweep, as a pure function of the sample index (issue #9): a
// configuration never depends on the order, the thread or the shard that computes it, which
// is what makes the runs bit-identical across thread counts, shards and resumes.
//   grid    points per swept coordinate, lo..hi inclusive, the first coordinate varying slowest
//   random  uniform in [lo, hi), from a counter-based hash of (seed, index, coordinate)
//           (SplitMix64 finalizer), not from a stream
//   halton  the Halton sequence (prime bases 2, 3, 5, ...) at index + 1, shifted by a seeded
//           Cranley-Patterson rotation per coordinate

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include <opspace/studies/study_spec.hpp>

namespace opspace::studies {

struct SweepDomain {
  std::vector<int> swept;        ///< coordinate indices
  std::vector<double> lo, hi;    ///< per swept coordinate
  Eigen::VectorXd fixed;         ///< the full q; swept entries are overwritten
};

class SweepSampler {
 public:
  /// `count`: samples (random, halton) or points per coordinate (grid). Throws UsageError when
  /// a grid would exceed 1e8 configurations or Halton has more than 64 coordinates.
  SweepSampler(SweepMethod method, long count, std::uint64_t seed, SweepDomain domain);
  long configurations() const { return configurations_; }
  Eigen::VectorXd configuration(long j) const;

 private:
  SweepMethod method_;
  long count_, configurations_ = 0;
  std::uint64_t seed_;
  SweepDomain domain_;
  std::vector<double> rotation_;  ///< halton
};

/// SplitMix64's finalizer.
std::uint64_t mix64(std::uint64_t x);
/// A uniform double in [0, 1) from (seed, a, b).
double hashUniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b);
/// The radical inverse of n in the given base.
double radicalInverse(std::uint64_t n, unsigned base);

}  // namespace opspace::studies
