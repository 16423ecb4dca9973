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
  /// A tree instead of a chain (#21: a torso with arms, a hand with fingers): each joint k > 1
  /// hangs, with this chance, from a uniformly drawn earlier moving link instead of the last
  /// one, and a second massless point link `tip_b` is fixed to a drawn moving link. At 0 (the
  /// default) no extra numbers are drawn, so a seed gives the same chain as before.
  double branch_chance = 0.0;
};

/// A chain base -> l1 -> ... -> ln -> tip of n one-coordinate joints with random unit axes,
/// random joint origins and orientations (any rpy), and random positive-definite inertias
/// (principal moments that satisfy the triangle inequality, in a random principal frame,
/// about an offset mass centre; masses 0.2-3 kg). The tip link is massless, on a fixed joint.
/// With branch_chance > 0 it is a tree (see RandomChainOptions). Throws BadInput for n < 1.
std::string randomChainUrdf(int n, std::mt19937& rng, const RandomChainOptions& options = {},
                            const std::string& name = "chain");

}  // namespace opspace
