#pragma once
// Subcommands register themselves at static-initialisation time:
//   static const bool registered = mapfw::app::register_command({"solve", "...", setup_fn, order});
// `setup` adds the CLI11 subcommand (options and callback) to the root app.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mapfw/core/exit_code.hpp"

namespace mapfw::app {

// What `mapfw --version` prints, and reports name as their maker.
inline constexpr const char* kMapfwVersion = "mapfw 0.1.0";

struct CommandSpec {
  std::string name;
  std::function<void(CLI::App& root)> setup;
  int order = 100;  // position in `mapfw --help`
};

bool register_command(CommandSpec spec);
std::vector<CommandSpec>& registered_commands();

// A subcommand that groups others (e.g. `bench`: `bench solve`, `bench soak`):
// the one already added to `root` under `name`, else a new one that requires a
// subcommand. Commands registering into one group call this with the same name.
CLI::App& command_group(CLI::App& root, const std::string& name, const std::string& description);

// Thrown by a command to end with a message and a non-zero exit code (core's one table).
struct CommandFailed : std::runtime_error {
  explicit CommandFailed(const std::string& message, ExitCode code = ExitCode::Failed)
      : std::runtime_error(message), exit_code(code) {}
  ExitCode exit_code;
};

}  // namespace mapfw::app
