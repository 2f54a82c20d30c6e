// mapfw: learning-based multi-agent path finding. `mapfw --help` lists the subcommands.
#include <algorithm>
#include <exception>
#include <iostream>

#include "command_registry.hpp"
#include "mapfw/core/errors.hpp"

namespace {
constexpr int kUsageError = 2;
}  // namespace

int main(int argc, char** argv) {
  CLI::App root{"mapfw: MAPF-World and LaCAM* for learning-based multi-agent path finding"};
  root.require_subcommand(1);
  root.set_version_flag("--version", "mapfw 0.1.0");
  auto commands = mapfw::app::registered_commands();
  std::stable_sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& command : commands) command.setup(root);
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); its own codes (106, 109, ...) all
    // mean "bad command line", which is 2 for every mapfw command (docs/service.md).
    return root.exit(e) == static_cast<int>(CLI::ExitCodes::Success) ? 0 : kUsageError;
  } catch (const mapfw::app::CommandFailed& e) {
    std::cerr << "mapfw: " << e.what() << "\n";
    return e.exit_code;
  } catch (const mapfw::InputError& e) {
    std::cerr << "mapfw: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mapfw: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
