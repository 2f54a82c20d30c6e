// A training run from its configuration: the row sources (stored shards, the online
// expert stream, their mix; held-out rows for validation), then the trainer's loop.
#include <chrono>
#include <iostream>
#include <stdexcept>
#include <thread>

#include "mapfw/core/comma_list.hpp"
#include "mapfw/train/options.hpp"
#include "mapfw/train/shard_source.hpp"
#include "mapfw/train/stream_source.hpp"
#include "mapfw/train/trainer.hpp"

namespace mapfw::train {

namespace {

// Independent seeds for the parts of a run that draw random numbers.
enum SeedTag : uint64_t { kTrainShardOrder = 1, kValShardOrder = 2, kMixOrder = 3, kTrainStream = 4, kValStream = 5 };

// The held-out rows do not depend on the run's --seed: every run (a fine-tune, an --eval-only
// of any weight file) on the same held-out shards and --val-rows sees the same rows, so their
// held-out figures compare. Training draws from --seed under other tags, so no held-out stream
// map is a training map.
constexpr uint64_t kHeldOutSeed = 0x6d617066772d7661ULL;

// The lists are split by core's comma-list rule (an empty list or item is an error naming the
// option), then each item is checked.
std::vector<int> parse_agents(const std::string& text) {
  std::vector<int> agents;
  for (const std::string& item : split_comma_list(text, "--stream-agents")) {
    try {
      const int n = std::stoi(item);
      if (n <= 0) throw std::invalid_argument(item);
      agents.push_back(n);
    } catch (const std::exception&) {
      throw std::invalid_argument("--stream-agents: '" + item + "' is not a positive agent count");
    }
  }
  return agents;
}

std::vector<std::string> parse_families(const std::string& text) {
  std::vector<std::string> families = split_comma_list(text, "--stream-families");
  for (const std::string& item : families)
    if (item != "random" && item != "mazes")
      throw std::invalid_argument("--stream-families: '" + item + "' is not a family (random, mazes)");
  return families;
}

tokens::StreamOptions stream_options(const TrainConfig& c, uint64_t seed) {
  tokens::StreamOptions o;
  o.families = parse_families(c.stream_families);
  o.agents = parse_agents(c.stream_agents);
  o.horizon = c.stream_episode_steps;
  o.expert.time_ms = c.stream_expert_seconds * 1000.0;
  o.seed = seed;
  o.threads = c.stream_threads > 0 ? c.stream_threads : std::max(1u, std::thread::hardware_concurrency());
  o.shuffle_rows = static_cast<size_t>(std::max(0, c.stream_shuffle_rows));
  return o;
}

// The online stream: LaCAM* solves instances as training goes.
std::unique_ptr<RowSource> make_stream(const TrainConfig& config, uint64_t seed, const std::string& name) {
  return std::make_unique<StreamRowSource>(stream_options(config, seed), name);
}

// The held-out rows: --val-shards, else the stream on held-out maps. `val_rows` is cut to the
// number of rows the shards hold, so that each held-out row counts once.
std::unique_ptr<RowSource> held_out_rows(const TrainConfig& config, int& val_rows, std::ostream& log) {
  if (config.val_shards.empty()) {
    // Held-out maps: the same generators under another seed (maps and instances are
    // drawn from the seed), so no training map is among them.
    return make_stream(config, Rng::derive(kHeldOutSeed, kValStream), "held-out stream maps");
  }
  auto shards = std::make_unique<ShardRowSource>(config.val_shards, Rng::derive(kHeldOutSeed, kValShardOrder),
                                                 static_cast<uint64_t>(config.shard_shuffle_rows), arrow::Split::Val);
  const int asked = config.val_row_count();
  if (static_cast<uint64_t>(asked) > shards->rows()) {
    val_rows = static_cast<int>(shards->rows());
    log << "mapfw train: the held-out shards hold " << shards->rows() << " rows, fewer than the " << asked
        << " asked for: evaluating on all of them\n";
  }
  return shards;
}

// --eval-only: the --init weights on the held-out rows, one evaluation, nothing written.
TrainSummary evaluate_only(TrainConfig config, std::unique_ptr<RowSource> val_rows, std::ostream& log) {
  const auto t0 = std::chrono::steady_clock::now();
  config.out_dir.clear();  // an --out given anyway gets no run files
  Trainer trainer(config, nullptr, std::move(val_rows), &log);
  TrainSummary summary;
  summary.device = trainer.device_name();
  summary.last_eval = trainer.evaluate();
  summary.best_val_loss = summary.last_eval.loss;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log << "eval " << config.init_weights << " | " << summary.last_eval.describe() << "\n";
  return summary;
}

}  // namespace

TrainSummary run_training(const TrainConfig& config, std::ostream& log) {
  validate(config);
  TrainConfig run_config = config;
  auto val_rows = held_out_rows(config, run_config.val_rows, log);
  if (config.eval_only) return evaluate_only(run_config, std::move(val_rows), log);
  const double stream_ratio = config.stream_ratio < 0 ? (config.shards.empty() ? 1.0 : 0.0) : config.stream_ratio;
  std::unique_ptr<RowSource> shard_rows, stream_rows, train_rows;
  if (stream_ratio < 1) {
    if (config.shards.empty()) throw std::invalid_argument("--stream-ratio below 1 needs --shards");
    shard_rows = std::make_unique<ShardRowSource>(config.shards, Rng::derive(config.seed, kTrainShardOrder),
                                                  static_cast<uint64_t>(config.shard_shuffle_rows));
  }
  if (stream_ratio > 0) {
    stream_rows = make_stream(config, Rng::derive(config.seed, kTrainStream), "online expert stream");
  }
  if (shard_rows && stream_rows) {
    train_rows = std::make_unique<MixedRowSource>(std::move(stream_rows), std::move(shard_rows), stream_ratio,
                                                  Rng::derive(config.seed, kMixOrder));
  } else {
    train_rows = shard_rows ? std::move(shard_rows) : std::move(stream_rows);
  }
  Trainer trainer(run_config, std::move(train_rows), std::move(val_rows), &log);
  return trainer.run();
}

}  // namespace mapfw::train
