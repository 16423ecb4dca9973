#pragma once
// Random serial chains as URDF documents: the generated models of the kernel's property test
// (tests/opspace/test_operational_space_kernel.cpp) and of the scaling benchmark
// (studies/benchmarks/bench_kernel.cpp). Every number is drawn from the caller's generator, so
// a seed reproduces the chain.

#include <random>
#include <string>

namespace opspace {

struct RandomChainOptions {
  double prismatic_fraction = 0.3;   ///< the rest: revolute (limited) and continuous, half each
  double fixed_link_chance = 0.2;    ///< after each joint, a fixed joint to a massive link
  double joint_offset = 0.3;         ///< joint origins uniform in [-offset, offset]^3 (m)
};

/// A chain base -> l1 -> ... -> ln -> tip of n one-coordinate joints with random unit axes,
/// random joint origins and orientations (any rpy), and random positive-definite inertias
/// (principal moments that satisfy the triangle inequality, in a random principal frame,
/// about an offset mass centre; masses 0.2-3 kg). The tip link is massless, on a fixed joint.
/// Throws std::invalid_argument for n < 1.
std::string randomChainUrdf(int n, std::mt19937& rng, const RandomChainOptions& options = {},
                            const std::string& name = "chain");

}  // namespace opspace
