// mapfw train: runs the trainer, the `mapfw-train` binary of the train layer, with the
// same arguments. The trainer is a separate executable on purpose: libtorch and its
// 286 shared libraries carry about 106 KiB of static TLS (readelf: OpenBLAS 60 KiB,
// glog 30 KiB) and, linked into `mapfw`,
// they made every thread with a small fixed stack fail to start (civetweb's metrics
// server in `mapfw serve`), and they slowed the start of every other subcommand.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "command_registry.hpp"

namespace {

namespace fs = std::filesystem;

// The build tree's trainer when CMake knew it, else one next to this executable, else PATH.
std::string trainer_path() {
#ifdef MAPFW_TRAIN_BINARY
  if (fs::exists(MAPFW_TRAIN_BINARY)) return MAPFW_TRAIN_BINARY;
#endif
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && fs::exists(self.parent_path() / "mapfw-train")) return (self.parent_path() / "mapfw-train").string();
  return "mapfw-train";
}

// Replaces this process with the trainer binary, `args` after its name.
[[noreturn]] void exec_trainer(const std::vector<std::string>& rest) {
  const std::string trainer = trainer_path();
  std::vector<std::string> args{trainer};
  for (const auto& a : rest) args.push_back(a);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execvp(trainer.c_str(), argv.data());
  throw mapfw::app::CommandFailed("train: cannot run the trainer '" + trainer + "': " + std::strerror(errno) +
                                      " (it is built only where CMake finds libtorch, see docs/training.md)", mapfw::ExitCode::Failed);
}

void setup(CLI::App& root) {
  auto* cmd = root.add_subcommand("train", "train MAPF-World (fast + world heads) on expert rows, export weights");
  cmd->footer("Runs the trainer (`mapfw-train`, built where libtorch is found) with these arguments; "
              "`mapfw train --help` prints its options. See docs/training.md.");
  cmd->prefix_command();        // every argument after `train` goes to the trainer untouched
  cmd->set_help_flag();         // ... --help included
  cmd->callback([cmd] { exec_trainer(cmd->remaining()); });
}

// mapfw bench train: the trainer's throughput benchmark, `mapfw-train bench` with these arguments.
void setup_bench(CLI::App& root) {
  CLI::App* bench = &mapfw::app::command_group(root, "bench", "Benchmarks (`mapfw bench <what> --help`)");
  auto* cmd = bench->add_subcommand("train", "trainer throughput: samples per CPU-second and per wall-second, "
                                             "old vs new settings, on tiny and small");
  cmd->footer("Runs `mapfw-train bench` with these arguments; `mapfw bench train --help` prints its options. "
              "See docs/training.md.");
  cmd->prefix_command();
  cmd->set_help_flag();
  cmd->callback([cmd] {
    std::vector<std::string> rest{"bench"};
    for (const auto& a : cmd->remaining()) rest.push_back(a);
    exec_trainer(rest);
  });
}

const bool registered = mapfw::app::register_command({"train", setup, 40});
const bool registered_bench = mapfw::app::register_command({"bench-train", setup_bench, 91});

}  // namespace
