// Runs a parsed command line and maps every failure to one exit code and one message (README
// "Exit codes"): the catch ladder of volrender and of volrender-mpi, which prints it from rank 0.
#pragma once
#include <string>

#include <CLI/CLI.hpp>

namespace vr::app {

struct Outcome {
  int exit_code = 0;
  std::string message;  // empty, or the text for stderr: "volrender: ..." lines, no final newline
};

// Parses argv into `app` (whose callbacks run the command) and catches what they throw. --help
// and --version print themselves and return exit 0 with no message.
Outcome run_command_line(CLI::App& app, int argc, char** argv);

}  // namespace vr::app
