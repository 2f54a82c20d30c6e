#pragma once
// The end of a command-line program's main(): `mapfw` and the harnesses in bench/ that stand
// beside it exit with the same codes and messages (docs/service.md): 0 done (or --help),
// 2 a bad command line or input, a CommandFailed's own code, 1 any other error.
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace mapfw::app {

// Parses argv with `cli` (its callbacks run a subcommand), then calls `run` when given, and
// turns what they throw into the exit code, the message on stderr after "PROGRAM: ".
int run_cli(CLI::App& cli, int argc, char** argv, const std::string& program, const std::function<void()>& run = {});

}  // namespace mapfw::app
