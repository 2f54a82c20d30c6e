// mapfw model: create and inspect MAPF-World weight files (docs/weights.md).
//   mapfw model init --config tiny --seed 1 -o tiny.mapfw   # random (untrained) weights
//   mapfw model info tiny.mapfw                             # config, parameters, sha256, metadata
// A model's name everywhere (results, reports, logs) is the SHA-256 of its file
// (eval::model_identity); the FNV-1a checksum is shown as what it is, an integrity check.
#include <iostream>

#include "command_registry.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/model/weights.hpp"

namespace {

struct Options {
  std::string config = "tiny", out, file;
  uint64_t seed = 1;
};

void init(const Options& o) {
  mapfw::model::ModelConfig config;
  try {
    config = mapfw::model::ModelConfig::preset(o.config);
  } catch (const std::invalid_argument& e) {
    throw mapfw::app::CommandFailed(std::string("--config: ") + e.what(), 2);
  }
  mapfw::model::Weights w = mapfw::model::random_weights(config, o.seed);
  w.metadata = R"({"init": "random", "preset": ")" + o.config + R"(", "seed": )" + std::to_string(o.seed) + "}";
  mapfw::model::write_weights(o.out, w);
  // Named by the bytes on disk, read back as every evaluation reads them.
  const std::string sha256 = mapfw::eval::model_identity(mapfw::model::read_weights(o.out).file_bytes());
  std::cout << "wrote " << o.out << ": " << o.config << " (" << config.describe() << "), " << w.parameter_count()
            << " parameters, random init seed " << o.seed << ", sha256 " << sha256 << "\n";
}

void info(const Options& o) {
  const mapfw::model::Weights w = mapfw::model::read_weights(o.file);
  const auto& c = w.config();
  std::cout << o.file << "\n  config      " << c.describe() << ", mlp_ratio " << c.mlp_ratio << ", ln_eps " << c.ln_eps
            << ", rms_eps " << c.rms_eps << ", rope_base " << c.rope_base << "\n  parameters  " << w.parameter_count()
            << " (fast path " << c.fast_parameter_count() << ")\n  tensors     " << w.specs().size()
            << "\n  sha256      " << mapfw::eval::model_identity(w.file_bytes())
            << "   (the model's name in results)\n  checksum    " << w.checksum()
            << "   (FNV-1a 64, an integrity check; older in-process eval rows, 16 hex digits, name the model by it)"
            << "\n  metadata    " << (w.metadata.empty() ? "-" : w.metadata)
            << "\n";
}

const bool registered = mapfw::app::register_command({"model", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("model", "Create (random init) or inspect MAPF-World weight files");
  cmd->require_subcommand(1);
  auto* init_cmd = cmd->add_subcommand("init", "Write randomly initialised weights (for tests, or as a training start)");
  init_cmd->add_option("--config", opts->config, "preset: tiny, small or base")->capture_default_str();
  init_cmd->add_option("--seed", opts->seed, "initialisation seed")->capture_default_str();
  init_cmd->add_option("-o,--out", opts->out, "weight file to write")->required();
  init_cmd->callback([opts] { init(*opts); });
  auto* info_cmd = cmd->add_subcommand(
      "info", "Print a weight file's configuration, parameter count, SHA-256 (its name in results), checksum and metadata");
  info_cmd->add_option("file", opts->file, "weight file")->required()->check(CLI::ExistingFile);
  info_cmd->callback([opts] { info(*opts); });
}, 60});

}  // namespace
