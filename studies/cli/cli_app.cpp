#include "cli_app.hpp"
#include <opspace/studies/detail/build_info.hpp>

#include <iostream>

#include "inspect_command.hpp"
#include <opspace/errors.hpp>

namespace opspace::studies::cli {

std::unique_ptr<CliApp> makeCliApp() {
  auto cli = std::make_unique<CliApp>();
  CLI::App& app = cli->app;
  app.option_defaults()->always_capture_default();  // every --help shows the defaults
  app.set_version_flag("--version", std::string("opspace ") + OPSPACE_VERSION + " (" + opspace::detail::gitDescribe() + ")");
  app.require_subcommand(1);
  cli->commands = {{"inspect", addInspectCommand(app)},
                   {"summary", addSummaryCommand(app)},
                   {"robots", addRobotsCommand(app)},
                   {"invariance", addInvarianceCommand(app)},
                   {"simulate", addSimulateCommand(app)},
                   {"theorem1", addTheorem1Command(app)},
                   {"singularities", addSingularitiesCommand(app)},
                   {"theorem2", addTheorem2Command(app)},
                   {"theorem3", addTheorem3Command(app)},
                   {"study", addStudyCommand(app)},
                   {"view", addViewCommand(app)},
                   {"paper", addPaperCommand(app)}};
  return cli;
}

int runParsed(CliApp& cli) {
  try {
    for (const auto& [name, run] : cli.commands) {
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

int cliMain(int argc, char** argv) {
  const std::unique_ptr<CliApp> cli = makeCliApp();
  try {
    cli->app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli->app.exit(e);  // --help
    std::cerr << "opspace: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {  // an option's own check, run while parsing
    std::cerr << "opspace: error: " << e.what() << "\n";
    return opspace::exitCode(e);
  }
  return runParsed(*cli);
}

}  // namespace opspace::studies::cli
