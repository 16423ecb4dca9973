#pragma once
// What every fuzz target holds its code under test to (docs/reliability.md "Fuzzing"):
//   - bad input is an opspace::Error (BadInput, ModelError, ...) or a documented failure;
//     any other exception escaping the public API is a finding (abort, so libFuzzer keeps
//     the input);
//   - a result is never NaN;
//   - and, through the sanitizers, no memory error, leak or undefined behaviour.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

#include <opspace/errors.hpp>

namespace opspace::fuzz {

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "opspace fuzz finding: %s\n", what.c_str());
  std::abort();
}

/// Runs f; an opspace::Error is the expected answer to bad input, anything else a finding.
template <class F>
void expectOnlyOpspaceErrors(const char* where, F&& f) {
  try {
    f();
  } catch (const opspace::Error&) {
  } catch (const std::exception& e) {
    finding(std::string(where) + ": an exception that is not an opspace::Error escaped: " + e.what());
  }
}

/// The input as a file (the scenario and spec loaders read paths), one per process.
inline std::string writeInput(const uint8_t* data, size_t size, const char* extension) {
  const std::string path = "/tmp/opspace-fuzz-" + std::to_string(::getpid()) + extension;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace opspace::fuzz
