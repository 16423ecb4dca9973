#include <opspace/studies/sweep_sampler.hpp>

#include <cmath>
#include <string>

#include <opspace/studies/usage_error.hpp>

namespace opspace::studies {

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

double hashUniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  const std::uint64_t h = mix64(mix64(mix64(seed) ^ a) ^ (b * 0xD1B54A32D192ED03ULL));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

double radicalInverse(std::uint64_t n, unsigned base) {
  double inv = 1.0 / base, f = inv, r = 0.0;
  while (n > 0) {
    r += f * static_cast<double>(n % base);
    n /= base;
    f *= inv;
  }
  return r;
}

namespace {
const unsigned kPrimes[64] = {2,   3,   5,   7,   11,  13,  17,  19,  23,  29,  31,  37,  41,  43,  47,  53,
                              59,  61,  67,  71,  73,  79,  83,  89,  97,  101, 103, 107, 109, 113, 127, 131,
                              137, 139, 149, 151, 157, 163, 167, 173, 179, 181, 191, 193, 197, 199, 211, 223,
                              227, 229, 233, 239, 241, 251, 257, 263, 269, 271, 277, 281, 283, 293, 307, 311};
}

SweepSampler::SweepSampler(SweepMethod method, long count, std::uint64_t seed, SweepDomain domain)
    : method_(method), count_(count), seed_(seed), domain_(std::move(domain)) {
  const size_t d = domain_.swept.size();
  if (method_ == SweepMethod::Grid) {
    double total = 1;
    for (size_t i = 0; i < d; ++i) total *= static_cast<double>(count_);
    if (total > 1e8)
      throw UsageError("the grid has " + std::to_string(count_) + "^" + std::to_string(d) +
                       " configurations, more than 1e8: sweep fewer coordinates or use random or halton");
    configurations_ = static_cast<long>(total);
  } else {
    configurations_ = count_;
  }
  if (method_ == SweepMethod::Halton) {
    if (d > 64) throw UsageError("halton supports up to 64 swept coordinates, got " + std::to_string(d));
    for (size_t i = 0; i < d; ++i) rotation_.push_back(hashUniform(seed_, 0xFFFFFFFFULL, i));
  }
}

Eigen::VectorXd SweepSampler::configuration(long j) const {
  Eigen::VectorXd q = domain_.fixed;
  const size_t d = domain_.swept.size();
  long rest = j;
  for (size_t k = 0; k < d; ++k) {
    double u = 0;
    switch (method_) {
      case SweepMethod::Grid: {
        long stride = 1;
        for (size_t m = k + 1; m < d; ++m) stride *= count_;
        const long idx = rest / stride;
        rest %= stride;
        u = static_cast<double>(idx) / static_cast<double>(count_ - 1);
        break;
      }
      case SweepMethod::Random: u = hashUniform(seed_, static_cast<std::uint64_t>(j), k); break;
      case SweepMethod::Halton: {
        u = radicalInverse(static_cast<std::uint64_t>(j) + 1, kPrimes[k]) + rotation_[k];
        u -= std::floor(u);
        break;
      }
    }
    q(domain_.swept[k]) = domain_.lo[k] + (domain_.hi[k] - domain_.lo[k]) * u;
  }
  return q;
}

}  // namespace opspace::studies
