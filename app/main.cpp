// mapfw: learning-based multi-agent path finding. `mapfw --help` lists the subcommands.
#include <algorithm>

#include "cli_main.hpp"
#include "command_registry.hpp"

int main(int argc, char** argv) {
  CLI::App root{"mapfw: MAPF-World and LaCAM* for learning-based multi-agent path finding"};
  root.require_subcommand(1);
  root.set_version_flag("--version", "mapfw 0.1.0");
  auto commands = mapfw::app::registered_commands();
  std::stable_sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& command : commands) command.setup(root);
  return mapfw::app::run_cli(root, argc, argv, "mapfw");
}
