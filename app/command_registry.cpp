#include "command_registry.hpp"

namespace mapfw::app {

std::vector<CommandSpec>& registered_commands() {
  static std::vector<CommandSpec> commands;  // function-local: safe during static init
  return commands;
}

bool register_command(CommandSpec spec) {
  registered_commands().push_back(std::move(spec));
  return true;
}

CLI::App& command_group(CLI::App& root, const std::string& name, const std::string& description) {
  for (CLI::App* sub : root.get_subcommands([&](CLI::App* a) { return a->get_name() == name; })) return *sub;
  CLI::App* group = root.add_subcommand(name, description);
  group->require_subcommand(1);
  return *group;
}

}  // namespace mapfw::app
