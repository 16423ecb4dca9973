#pragma once
// The mutation tests of the paper's claims register themselves here (claim id -> test names),
// so that PaperClaims.EveryRegisteredClaimHasAMutation can fail when a claim has none; and the
// helpers both mutation test files use.

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include <opspace/studies/paper/claims.hpp>

namespace opspace::studies::paper {

inline std::map<std::string, std::set<std::string>>& mutationRegistry() {
  static std::map<std::string, std::set<std::string>> registry;
  return registry;
}

struct RegisterMutation {
  RegisterMutation(const char* claim, const char* test) { mutationRegistry()[claim].insert(test); }
};

/// The names of a claim's checks that failed.
inline std::set<std::string> failedSet(const ClaimResult& r) {
  std::set<std::string> out;
  for (const auto& k : r.checks)
    if (!k.pass()) out.insert(k.name);
  return out;
}

inline void expectEveryCheckJudged(const ClaimResult& r) {
  for (const auto& k : r.checks) EXPECT_GT(k.evaluated, 0) << r.id << ": " << k.name << " judged nothing";
}

}  // namespace opspace::studies::paper

/// A mutation test of claim `claim` (its id in registeredClaims()): TEST(PaperClaimMutations, Name).
#define CLAIM_MUTATION_TEST(claim, Name)                                                   \
  const ::opspace::studies::paper::RegisterMutation register_mutation_##Name(claim, #Name); \
  TEST(PaperClaimMutations, Name)
