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

}  // namespace mapfw::app
