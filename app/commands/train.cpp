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

void setup(CLI::App& root) {
  auto* cmd = root.add_subcommand("train", "train MAPF-World (fast + world heads) on expert rows, export weights");
  cmd->footer("Runs the trainer (`mapfw-train`, built where libtorch is found) with these arguments; "
              "`mapfw train --help` prints its options. See docs/training.md.");
  cmd->prefix_command();        // every argument after `train` goes to the trainer untouched
  cmd->set_help_flag();         // ... --help included
  cmd->callback([cmd] {
    const std::string trainer = trainer_path();
    std::vector<std::string> args{trainer};
    for (const auto& a : cmd->remaining()) args.push_back(a);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execvp(trainer.c_str(), argv.data());
    throw mapfw::app::CommandFailed("train: cannot run the trainer '" + trainer + "': " + std::strerror(errno) +
                                        " (it is built only where CMake finds libtorch, see docs/training.md)",
                                    1);
  });
}

const bool registered = mapfw::app::register_command({"train", setup, 40});

}  // namespace
