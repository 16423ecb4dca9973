// libFuzzer target: the command line's argument parsing (docs/reliability.md "Fuzzing").
// Input: whitespace-separated arguments after `opspace`. Every command line is parsed by the
// real application (cli_app.hpp); the commands that only read and print (inspect, robots,
// singularities without --sweep-joint) also run. The rest write run folders, so they are
// parsed only. Their output goes to a null buffer.

#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_app.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 4096) return 0;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::vector<std::string> tokens{"opspace"};
  for (std::string t; in >> t && tokens.size() < 48;) tokens.push_back(t);
  std::vector<char*> argv;
  for (auto& t : tokens) argv.push_back(t.data());
  argv.push_back(nullptr);

  std::ostringstream null_out, null_err;
  std::streambuf* const out = std::cout.rdbuf(null_out.rdbuf());
  std::streambuf* const err = std::cerr.rdbuf(null_err.rdbuf());
  const std::unique_ptr<opspace::studies::cli::CliApp> cli = opspace::studies::cli::makeCliApp();
  bool parsed = false;
  try {
    cli->app.parse(static_cast<int>(tokens.size()), argv.data());
    parsed = true;
  } catch (const CLI::ParseError&) {
  } catch (const opspace::Error&) {  // an option's own check (cliMain reports it, exit 2)
  } catch (const std::exception& e) {
    std::cout.rdbuf(out);
    std::cerr.rdbuf(err);
    opspace::fuzz::finding(std::string("parsing threw something other than CLI::ParseError: ") + e.what());
  }
  if (parsed && tokens.size() > 1) {
    const std::string& command = tokens[1];
    bool sweep = false;
    for (const auto& t : tokens) sweep = sweep || t.rfind("--sweep-joint", 0) == 0 || t.rfind("--out", 0) == 0;
    if (command == "inspect" || command == "robots" || (command == "singularities" && !sweep))
      (void)opspace::studies::cli::runParsed(*cli);  // exceptions become exit codes inside
  }
  std::cout.rdbuf(out);
  std::cerr.rdbuf(err);
  return 0;
}
