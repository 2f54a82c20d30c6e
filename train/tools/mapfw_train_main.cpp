// mapfw-train: the trainer without the `mapfw` binary's CLI library, for machines that
// have only a compiler, Eigen and PyTorch (scripts/train-gpu.sh). Same options as
// `mapfw train` (mapfw/train/options.hpp). `mapfw-train bench ...` is the throughput
// benchmark (`mapfw bench train`, mapfw/train/bench.hpp).
#include <iostream>
#include <string>
#include <vector>

#include "mapfw/core/errors.hpp"
#include "mapfw/train/bench.hpp"
#include "mapfw/train/options.hpp"
#include "mapfw/train/trainer.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && args[0] == "bench") {
    return mapfw::train::train_bench_main(std::vector<std::string>(args.begin() + 1, args.end()), std::cout, std::cerr);
  }
  for (const auto& arg : args) {
    if (arg == "--help" || arg == "-h") {
      std::cout << mapfw::train::train_usage("mapfw-train");
      return 0;
    }
  }
  try {
    mapfw::train::TrainConfig config;
    mapfw::train::parse_train_args(args, config);
    const auto summary = mapfw::train::run_training(config, std::cout);
    if (config.eval_only) {
      std::cout << "mapfw-train: evaluated " << config.init_weights << " on " << summary.last_eval.rows
                << " held-out rows in " << summary.seconds << " s on " << summary.device << "\n";
      return 0;
    }
    std::cout << "mapfw-train: " << summary.steps << " steps, " << summary.samples << " samples in "
              << summary.seconds << " s on " << summary.device << "; weights " << summary.weights_path << "\n";
    return 0;
  } catch (const mapfw::InputError& e) {
    std::cerr << "mapfw-train: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mapfw-train: error: " << e.what() << "\n";
    return 1;
  }
}
