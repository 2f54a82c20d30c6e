#include "cli_main.hpp"

#include <algorithm>
#include <exception>
#include <iostream>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/core/errors.hpp"

namespace mapfw::app {

namespace {
}  // namespace

// "did you mean eval?" for a word that names no subcommand where one is expected: the first word
// of argv that is not an option and not a subcommand of the command it follows.
void suggest_subcommand(CLI::App& cli, int argc, char** argv, const std::string& program) {
  CLI::App* app = &cli;
  std::string path = program;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return;  // options: the subcommand words come first
    std::vector<std::string> names, command_of;  // every name and alias, and the command it names
    CLI::App* next = nullptr;
    for (CLI::App* sub : app->get_subcommands([](CLI::App*) { return true; })) {
      names.push_back(sub->get_name());
      command_of.push_back(sub->get_name());
      for (const auto& alias : sub->get_aliases()) names.push_back(alias), command_of.push_back(sub->get_name());
      if (sub->check_name(word)) next = sub;
    }
    if (names.empty()) return;
    if (!next) {
      const std::string near = nearest_name(word, names);
      if (!near.empty()) {
        const size_t k = static_cast<size_t>(std::find(names.begin(), names.end(), near) - names.begin());
        std::cerr << path << ": '" << word << "' is no command; did you mean " << command_of[k] << "?\n";
      }
      return;
    }
    app = next;
    path += " " + word;
  }
}

int run_cli(CLI::App& cli, int argc, char** argv, const std::string& program, const std::function<void()>& run) {
  try {
    cli.parse(argc, argv);
    if (run) run();
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); its own codes (106, 109, ...) all
    // mean "bad command line", which is 2 for every mapfw program.
    const int code = cli.exit(e) == static_cast<int>(CLI::ExitCodes::Success) ? 0 : exit_status(ExitCode::Usage);
    if (code != 0) suggest_subcommand(cli, argc, argv, program);
    return code;
  } catch (const CommandFailed& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return exit_status(e.exit_code);
  } catch (const InputError& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return exit_status(ExitCode::Usage);
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return exit_status(ExitCode::Failed);
  }
  return 0;
}

}  // namespace mapfw::app
