// How far the bf16 and int8 engines are from fp32 on real observations
// (docs/model.md, "Precision"): for each model, the share of observations whose
// fast-path action (argmax of the 5 logits) is the fp32 engine's, and the largest
// difference of any action logit; for models with a world head also the share of
// world-head argmax tokens (256 positions an observation) that agree.
//   build/bench/model/model_precision_quality SHARD_OR_DIR... [--rows N] [--model FILE]...
// Shapes: tiny, small (our presets, random weights), MAPF-GPT 2M and 6M (fast-only,
// random weights), and every --model FILE (e.g. the committed checkpoint).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mapfw/model/engine.hpp"
#include "mapfw/tokens/shard.hpp"
#include "mapfw/tokens/sre.hpp"
#include "bench_config.hpp"

using namespace mapfw;
using model::Precision;

namespace {

struct Observations {
  std::vector<uint8_t> tokens;
  size_t count = 0;
};

Observations read_observations(const std::vector<std::string>& inputs, size_t want) {
  std::vector<std::string> files;
  for (const std::string& in : inputs) {
    if (std::filesystem::is_directory(in)) {
      for (const auto& e : std::filesystem::directory_iterator(in))
        if (e.is_regular_file() && e.path().filename().string().starts_with("shard-")) files.push_back(e.path().string());
    } else {
      files.push_back(in);
    }
  }
  std::sort(files.begin(), files.end());
  Observations o;
  for (const std::string& f : files) {
    const tokens::ShardRows rows = tokens::ShardReader(f).read_all();
    // Every k-th row, so the observations spread over episodes, agents and steps.
    const size_t stride = std::max<size_t>(1, rows.size() / std::max<size_t>(1, want / files.size()));
    for (size_t r = 0; r < rows.size() && o.count < want; r += stride, ++o.count) {
      const auto row = rows.obs_row(r);
      o.tokens.insert(o.tokens.end(), row.begin(), row.end());
    }
  }
  return o;
}

struct Agreement {
  size_t same = 0, world_same = 0;
  double max_diff = 0, world_max_diff = 0;
};

int argmax(const float* v, int n) { return static_cast<int>(std::max_element(v, v + n) - v); }

// One engine's outputs on a chunk of observations.
struct Outputs {
  std::vector<float> actions, world;
  void run(model::Engine& e, std::span<const uint8_t> tokens, std::span<const float> sre, bool with_world) {
    actions.resize(tokens.size() / 256 * model::kFastActionLogits);
    if (with_world) {
      world.resize(tokens.size() * e.config().vocab);
      e.hybrid(tokens, sre, actions, world);
    } else {
      e.fast(tokens, actions);
    }
  }
};

void accumulate(const Outputs& x, const Outputs& ref, int vocab, Agreement& a) {
  const size_t count = ref.actions.size() / model::kFastActionLogits;
  for (size_t i = 0; i < count; ++i) {
    const float* p = x.actions.data() + i * model::kFastActionLogits;
    const float* r = ref.actions.data() + i * model::kFastActionLogits;
    a.same += argmax(p, model::kFastActionLogits) == argmax(r, model::kFastActionLogits);
    for (int k = 0; k < model::kFastActionLogits; ++k) a.max_diff = std::max(a.max_diff, double(std::abs(p[k] - r[k])));
  }
  for (size_t i = 0; i < ref.world.size() / vocab; ++i) {
    a.world_same += argmax(x.world.data() + i * vocab, vocab) == argmax(ref.world.data() + i * vocab, vocab);
    for (int k = 0; k < vocab; ++k)
      a.world_max_diff = std::max(a.world_max_diff, double(std::abs(x.world[i * vocab + k] - ref.world[i * vocab + k])));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> inputs, models;
  size_t rows = 10000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rows" && i + 1 < argc) rows = std::strtoul(argv[++i], nullptr, 10);
    else if (a == "--model" && i + 1 < argc) models.push_back(argv[++i]);
    else inputs.push_back(a);
  }
  if (inputs.empty()) {
    std::fprintf(stderr, "usage: %s SHARD_OR_DIR... [--rows N] [--model FILE]...\n", argv[0]);
    return 2;
  }
  const Observations obs = read_observations(inputs, rows);
  std::printf("%zu observations from %zu input(s); CPU runs bf16: %s, int8: %s\n", obs.count, inputs.size(),
              model::cpu_supports(Precision::Bf16) ? "yes" : "no (fp32)", model::cpu_supports(Precision::Int8) ? "yes" : "no (fp32)");
  std::vector<std::pair<std::string, std::shared_ptr<const model::Weights>>> nets;
  for (const char* shape : {"tiny", "small", "gpt-2m", "gpt-6m"}) {
    setenv("MAPFW_BENCH_CONFIG", shape, 1);
    nets.push_back({std::string(shape) + " (random)", std::make_shared<const model::Weights>(model::random_weights(bench::bench_config(), 1))});
  }
  for (const std::string& m : models) nets.push_back({m, std::make_shared<const model::Weights>(model::read_weights(m))});
  std::printf("%-28s %-5s %9s %13s %12s %14s\n", "model", "prec", "top-1", "max |dlogit|", "world top-1", "world max |d|");
  constexpr size_t kChunk = 256;  // observations a pass (the world logits of 10,000 would not fit)
  for (const auto& [name, w] : nets) {
    const bool world = w->config().world;
    const int vocab = w->config().vocab;
    model::Engine ref(w, {.threads = 0});
    std::vector<std::unique_ptr<model::Engine>> engines;
    for (Precision p : {Precision::Bf16, Precision::Int8})
      engines.push_back(std::make_unique<model::Engine>(w, model::EngineOptions{.threads = 0, .precision = p}));
    Agreement agree[2];
    Outputs r, x;
    std::vector<float> sre;
    for (size_t begin = 0; begin < obs.count; begin += kChunk) {
      const size_t n = std::min(kChunk, obs.count - begin);
      const std::span<const uint8_t> tokens(obs.tokens.data() + begin * 256, n * 256);
      if (world) {
        sre.resize(n * 256 * model::kSreFeatures);
        for (size_t i = 0; i < n; ++i)
          tokens::sre_features(tokens.subspan(i * 256, 256), std::span<float>(sre).subspan(i * 256 * model::kSreFeatures, 256 * model::kSreFeatures),
                               ref.sre_convention());
      }
      r.run(ref, tokens, sre, world);
      for (int k = 0; k < 2; ++k) {
        x.run(*engines[k], tokens, sre, world);
        accumulate(x, r, vocab, agree[k]);
      }
    }
    for (int k = 0; k < 2; ++k) {
      const Agreement& a = agree[k];
      const char* prec = model::precision_name(engines[k]->precision());
      if (world)
        std::printf("%-28s %-5s %8.2f%% %13.4f %11.2f%% %14.4f\n", name.c_str(), prec, 100.0 * a.same / obs.count,
                    a.max_diff, 100.0 * a.world_same / (obs.count * 256.0), a.world_max_diff);
      else
        std::printf("%-28s %-5s %8.2f%% %13.4f %12s %14s\n", name.c_str(), prec, 100.0 * a.same / obs.count, a.max_diff, "-", "-");
    }
    std::fflush(stdout);
  }
  return 0;
}
