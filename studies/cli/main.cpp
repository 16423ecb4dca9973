// opspace: the command line. Subcommands live in their own files.

#include <CLI/CLI.hpp>
#include <iostream>

#include "inspect_command.hpp"
#include <opspace/errors.hpp>
#include <string>

int main(int argc, char** argv) {
  CLI::App app{"opspace - Khatib's operational space framework, verified"};
  app.option_defaults()->always_capture_default();  // every --help shows the defaults
  app.set_version_flag("--version", std::string("opspace ") + OPSPACE_VERSION + " (" + OPSPACE_GIT_DESCRIBE + ")");
  app.require_subcommand(1);
  const auto inspect = opspace::studies::cli::addInspectCommand(app);
  const auto summary = opspace::studies::cli::addSummaryCommand(app);
  const auto robots = opspace::studies::cli::addRobotsCommand(app);
  const auto invariance = opspace::studies::cli::addInvarianceCommand(app);
  const auto simulate = opspace::studies::cli::addSimulateCommand(app);
  const auto theorem1 = opspace::studies::cli::addTheorem1Command(app);
  const auto singularities = opspace::studies::cli::addSingularitiesCommand(app);
  const auto theorem2 = opspace::studies::cli::addTheorem2Command(app);
  const auto theorem3 = opspace::studies::cli::addTheorem3Command(app);
  const auto study = opspace::studies::cli::addStudyCommand(app);
  const auto paper = opspace::studies::cli::addPaperCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "opspace: error: " << e.what() << "\n";
    return 2;
  }
  try {
    for (const auto& run : {inspect, summary, robots, invariance, simulate, theorem1, singularities, theorem2, theorem3, study, paper}) {
      const int rc = run();
      if (rc >= 0) return rc;
    }
  } catch (const std::exception& e) {
    // Bad input (opspace::BadInput: a file, field, argument or value) exits with 2, any other
    // failure with 1 (docs/cli.md).
    std::cerr << "opspace: error: " << e.what() << "\n";
    return opspace::exitCode(e);
  }
  return 0;
}
