// mapfw: learning-based multi-agent path finding. `mapfw --help` lists the subcommands.
#include <algorithm>

#include "cli_main.hpp"
#include "command_registry.hpp"

int main(int argc, char** argv) {
  CLI::App root{"mapfw: MAPF-World and LaCAM* for learning-based multi-agent path finding"};
  root.require_subcommand(1);
  // Every option's default in --help, for every subcommand (they inherit these option defaults).
  root.option_defaults()->always_capture_default();
  root.set_version_flag("--version", mapfw::app::kMapfwVersion);
  auto commands = mapfw::app::registered_commands();
  std::stable_sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& command : commands) command.setup(root);
  return mapfw::app::run_cli(root, argc, argv, "mapfw");
}
