// mapfw train: trains MAPF-World (libtorch) and writes the engine's weight file.
// Compiled only where the train layer exists (it needs libtorch); the options are
// the train layer's one table (mapfw/train/options.hpp), shared with `mapfw-train`.
#ifdef MAPFW_HAVE_TRAIN
#include <iostream>
#include <memory>

#include "command_registry.hpp"
#include "mapfw/train/options.hpp"
#include "mapfw/train/trainer.hpp"

namespace {

void setup(CLI::App& root) {
  auto config = std::make_shared<mapfw::train::TrainConfig>();
  auto* cmd = root.add_subcommand("train", "train MAPF-World (fast + world heads) on expert rows, export weights");
  cmd->footer(
      "Rows come from --shards (mapfw dataset generate), from the online LaCAM* stream, or a mix "
      "(--stream-ratio). Writes <out>/train.log, metrics.csv, last.ckpt, best.ckpt, best.mfw and model.mfw. "
      "See docs/training.md.");
  for (auto& option : mapfw::train::train_options(*config)) {
    const std::string flag = "--" + option.name;
    if (option.flag) {
      cmd->add_flag_callback(flag, [set = option.set] { set(""); }, option.help);
    } else {
      cmd->add_option_function<std::string>(flag, [set = option.set](const std::string& v) { set(v); }, option.help)
          ->default_str(option.current());
    }
  }
  cmd->callback([config] {
    try {
      const auto summary = mapfw::train::run_training(*config, std::cout);
      std::cout << "trained " << summary.steps << " steps (" << summary.samples << " samples, "
                << static_cast<long>(summary.samples_per_second) << " samples/s on " << summary.device
                << "); held-out loss " << summary.last_eval.loss << ", action accuracy "
                << summary.last_eval.action_accuracy << "; weights " << summary.weights_path << "\n";
    } catch (const std::invalid_argument& e) {
      throw mapfw::app::CommandFailed(std::string("train: ") + e.what(), 2);
    }
  });
}

const bool registered = mapfw::app::register_command({"train", setup, 40});

}  // namespace
#endif
