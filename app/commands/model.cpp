// mapfw model: create and inspect MAPF-World weight files (docs/weights.md), and
// move models between them and PyTorch checkpoints (docs/interop.md).
//   mapfw model init --config tiny --seed 1 -o tiny.mapfw   # random (untrained) weights
//   mapfw model info tiny.mapfw                             # config, parameters, sha256, metadata
//   mapfw model import --from mapf-gpt ckpt.pt --out gpt.mfw
//   mapfw model export --to mapf-world model.mfw --out ckpt.pt
//   mapfw model forward --model gpt.mfw --tokens obs.txt [--world]   # or: mapfw tokens --json ... | ... --tokens -
// A model's name everywhere (results, reports, logs) is the SHA-256 of its content
// (eval::model_identity: configuration and tensors, the same after export and import);
// the SHA-256 of the file is its provenance (and its key in the service's model store);
// the FNV-1a checksum is shown as what it is, an integrity check.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "command_registry.hpp"
#include "observation_input.hpp"
#include "precision_option.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/interop/checkpoint.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/model/weights.hpp"
#include "mapfw/tokens/sre.hpp"

namespace {

struct Options {
  std::string config = "tiny", out, file;
  uint64_t seed = 1;
  std::string format, name, tokens;
  int backbone_heads = 0;
  bool world = false, json = false;
  int threads = 0;
  std::string precision;
};

mapfw::interop::CheckpointFormat format_of(const std::string& name, const char* option) {
  try {
    return mapfw::interop::parse_checkpoint_format(name);
  } catch (const std::invalid_argument& e) {
    throw mapfw::app::CommandFailed(std::string(option) + ": " + e.what(), mapfw::ExitCode::Usage);
  }
}

// "model M (file sha256 F)": the name results use, then the file's provenance.
std::string names(const mapfw::model::Weights& w) {
  return "model " + mapfw::eval::model_identity(w) + " (file sha256 " + mapfw::sha256_hex(w.file_bytes()) + ")";
}

void import_cmd(const Options& o) {
  mapfw::interop::ImportOptions io;
  io.name = o.name;
  io.backbone_heads = o.backbone_heads;
  const auto format = format_of(o.format, "--from");
  auto imported = mapfw::interop::import_checkpoint(o.file, format, io);
  mapfw::model::write_weights(o.out, imported.weights);
  const mapfw::model::Weights back = mapfw::model::read_weights(o.out);  // named by the bytes on disk
  for (const std::string& n : imported.notes) std::cerr << "note: " << n << "\n";
  std::cout << "imported " << o.file << " (" << mapfw::interop::checkpoint_format_name(format) << ") -> " << o.out
            << ": " << back.config().describe() << ", " << back.parameter_count() << " parameters, " << names(back) << "\n";
}

void export_cmd(const Options& o) {
  const auto format = format_of(o.format, "--to");
  const mapfw::model::Weights w = mapfw::model::read_weights(o.file);
  for (const std::string& n : mapfw::interop::export_checkpoint(w, format, o.out)) std::cerr << "note: " << n << "\n";
  std::cout << "exported " << o.file << " (" << w.config().describe() << ") -> " << o.out << " ("
            << mapfw::interop::checkpoint_format_name(format) << ")\n";
}

void forward_cmd(const Options& o) {
  mapfw::model::EngineOptions eo;
  eo.threads = o.threads;
  eo.precision = mapfw::app::precision_of(o.precision);
  auto engine = mapfw::model::load_engine(o.file, eo);
  if (o.world && !engine->has_world_head())
    throw mapfw::app::CommandFailed("--world: " + o.file + ": the model has no world head (a fast-only model)", mapfw::ExitCode::Usage);
  const std::vector<uint8_t> tokens = mapfw::app::read_observations(o.tokens, engine->config().vocab);
  const size_t n = tokens.size() / 256, vocab = static_cast<size_t>(engine->config().vocab);
  std::vector<float> fast(n * 5), world;
  if (o.world) {
    std::vector<float> sre(n * 256 * mapfw::tokens::kSreDims);
    for (size_t i = 0; i < n; ++i)
      mapfw::tokens::sre_features(std::span(tokens).subspan(i * 256, 256),
                                  std::span(sre).subspan(i * 256 * mapfw::tokens::kSreDims, 256 * mapfw::tokens::kSreDims),
                                  engine->sre_convention());
    world.resize(n * 256 * vocab);
    engine->hybrid(tokens, sre, fast, world);
  } else {
    engine->fast(tokens, fast);
  }
  char buf[32];
  for (size_t i = 0; i < n; ++i) {
    std::string line = "{\"fast\":[";
    for (int a = 0; a < 5; ++a) {
      std::snprintf(buf, sizeof buf, "%.9g", fast[i * 5 + a]);
      if (a) line += ',';
      line += buf;
    }
    line += "]";
    if (o.world) {
      line += ",\"world_argmax\":[";
      for (size_t p = 0; p < 256; ++p) {
        const float* row = world.data() + (i * 256 + p) * vocab;
        if (p) line += ',';
        line += std::to_string(std::max_element(row, row + vocab) - row);
      }
      line += "]";
    }
    std::cout << line << "}\n";
  }
}

void init(const Options& o) {
  mapfw::model::ModelConfig config;
  try {
    config = mapfw::model::ModelConfig::preset(o.config);
  } catch (const std::invalid_argument& e) {
    throw mapfw::app::CommandFailed(std::string("--config: ") + e.what(), mapfw::ExitCode::Usage);
  }
  mapfw::model::Weights w = mapfw::model::random_weights(config, o.seed);
  w.metadata = R"({"init": "random", "preset": ")" + o.config + R"(", "seed": )" + std::to_string(o.seed) + "}";
  mapfw::model::write_weights(o.out, w);
  // Named by the bytes on disk, read back as every evaluation reads them.
  std::cout << "wrote " << o.out << ": " << o.config << " (" << config.describe() << "), " << w.parameter_count()
            << " parameters, random init seed " << o.seed << ", " << names(mapfw::model::read_weights(o.out)) << "\n";
}

void info(const Options& o) {
  const mapfw::model::Weights w = mapfw::model::read_weights(o.file);
  const auto& c = w.config();
  std::cout << o.file << "\n  config      " << c.describe() << ", mlp_ratio " << c.mlp_ratio << ", ln_eps " << c.ln_eps
            << ", rms_eps " << c.rms_eps << ", rope_base " << c.rope_base << "\n  parameters  " << w.parameter_count()
            << " (fast path " << c.fast_parameter_count() << ")\n  tensors     " << w.specs().size()
            << "\n  model       " << mapfw::eval::model_identity(w)
            << "   (the model's name in results: SHA-256 of its configuration and tensors)"
            << "\n  file sha256 " << mapfw::sha256_hex(w.file_bytes())
            << "   (provenance: this file's bytes, as sha256sum prints them; the service stores and fetches it by this)"
            << "\n  checksum    " << w.checksum()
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

  auto* import_c = cmd->add_subcommand("import", "Convert a PyTorch checkpoint (MAPF-GPT or the MAPF-World release) into a weight file");
  import_c->add_option("--from", opts->format, "checkpoint format: mapf-gpt or mapf-world")->required();
  import_c->add_option("checkpoint", opts->file, "the torch.save file (.pt)")->required()->check(CLI::ExistingFile);
  import_c->add_option("-o,--out", opts->out, "weight file to write")->required();
  import_c->add_option("--name", opts->name, "the model's name in the file's metadata (default: the checkpoint's file name)");
  import_c->add_option("--backbone-heads", opts->backbone_heads,
                       "mapf-world only: the backbone's attention heads, for shapes other than the release's presets");
  import_c->callback([opts] { import_cmd(*opts); });

  auto* export_c = cmd->add_subcommand("export", "Write a weight file as a PyTorch checkpoint for MAPF-GPT's or the release's code");
  export_c->add_option("--to", opts->format, "checkpoint format: mapf-gpt or mapf-world")->required();
  export_c->add_option("file", opts->file, "weight file")->required()->check(CLI::ExistingFile);
  export_c->add_option("-o,--out", opts->out, "checkpoint to write (.pt)")->required();
  export_c->callback([opts] { export_cmd(*opts); });

  auto* forward_c = cmd->add_subcommand("forward", "Run the network on token lines and print its logits as JSON lines (parity checks, debugging)");
  forward_c->add_option("--model", opts->file, "weight file")->required()->check(CLI::ExistingFile);
  forward_c
      ->add_option("--tokens", opts->tokens,
                   "observations, one a line: 256 token ids separated by spaces, or a JSON line of `mapfw tokens --json`; "
                   "- reads standard input")
      ->required()
      ->check(CLI::Validator([](std::string& path) { return path == "-" ? std::string() : CLI::ExistingFile(path); },
                             "FILE or -"));
  forward_c->add_flag("--world", opts->world, "also run the world head and print each position's argmax token");
  // JSON lines are its one format, so they are the default; --json stays accepted for older scripts.
  forward_c->add_flag("--json", opts->json, "print one JSON line per observation (the default and only format)");
  forward_c->add_option("--threads", opts->threads, "engine threads (0: all)");
  mapfw::app::add_precision_option(forward_c, opts->precision);
  forward_c->callback([opts] { forward_cmd(*opts); });
}, 60});

}  // namespace
