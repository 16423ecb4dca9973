#pragma once
// The `opspace` command line as a library: main.cpp and the CLI fuzz target (tests/fuzz) build
// the same application, so what the fuzzer parses is what users run.

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace opspace::studies::cli {

struct CliApp {
  CLI::App app{"opspace - Khatib's operational space framework, verified"};
  /// Each subcommand's name and the action that runs it once parsed (-1: not this one).
  std::vector<std::pair<std::string, std::function<int()>>> commands;
};

/// Every subcommand registered, nothing parsed.
std::unique_ptr<CliApp> makeCliApp();

/// Runs the parsed subcommand. Exceptions become "opspace: error: ..." on stderr and the exit
/// code of opspace::exitCode (2 for bad input, 1 for any other failure).
int runParsed(CliApp& cli);

/// main(): parse (CLI11's errors exit 2, --help 0) and run.
int cliMain(int argc, char** argv);

}  // namespace opspace::studies::cli
