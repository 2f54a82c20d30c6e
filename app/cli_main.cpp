#include "cli_main.hpp"

#include <exception>
#include <iostream>

#include "command_registry.hpp"
#include "mapfw/core/errors.hpp"

namespace mapfw::app {

namespace {
constexpr int kUsageError = 2;
}  // namespace

int run_cli(CLI::App& cli, int argc, char** argv, const std::string& program, const std::function<void()>& run) {
  try {
    cli.parse(argc, argv);
    if (run) run();
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); its own codes (106, 109, ...) all
    // mean "bad command line", which is 2 for every mapfw program.
    return cli.exit(e) == static_cast<int>(CLI::ExitCodes::Success) ? 0 : kUsageError;
  } catch (const CommandFailed& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return e.exit_code;
  } catch (const InputError& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return kUsageError;
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace mapfw::app
