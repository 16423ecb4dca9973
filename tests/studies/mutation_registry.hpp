#pragma once
// The mutation tests of the paper's claims register themselves here (claim id -> test names),
// so that PaperClaims.EveryRegisteredClaimHasAMutation can fail when a claim has none.

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

namespace opspace::studies::paper {

inline std::map<std::string, std::set<std::string>>& mutationRegistry() {
  static std::map<std::string, std::set<std::string>> registry;
  return registry;
}

struct RegisterMutation {
  RegisterMutation(const char* claim, const char* test) { mutationRegistry()[claim].insert(test); }
};

}  // namespace opspace::studies::paper

/// A mutation test of claim `claim` (its id in registeredClaims()): TEST(PaperClaimMutations, Name).
#define CLAIM_MUTATION_TEST(claim, Name)                                                   \
  const ::opspace::studies::paper::RegisterMutation register_mutation_##Name(claim, #Name); \
  TEST(PaperClaimMutations, Name)
