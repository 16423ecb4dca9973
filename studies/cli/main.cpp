// opspace: the command line. The application is cli_app.cpp; each subcommand lives in its own file.

#include "cli_app.hpp"

int main(int argc, char** argv) { return opspace::studies::cli::cliMain(argc, argv); }
