// A training run from its configuration: the row sources (stored shards, the online
// expert stream, their mix; held-out rows for validation), then the trainer's loop.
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

}  // namespace

TrainSummary run_training(const TrainConfig& config, std::ostream& log) {
  validate(config);
  const double stream_ratio = config.stream_ratio < 0 ? (config.shards.empty() ? 1.0 : 0.0) : config.stream_ratio;
  std::unique_ptr<RowSource> shard_rows, stream_rows, train_rows, val_rows;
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
  if (!config.val_shards.empty()) {
    val_rows = std::make_unique<ShardRowSource>(config.val_shards, Rng::derive(config.seed, kValShardOrder),
                                                static_cast<uint64_t>(config.shard_shuffle_rows));
  } else {
    // Held-out maps: the same generators under another seed (maps and instances are
    // drawn from the seed), so no training map is among them.
    val_rows = make_stream(config, Rng::derive(config.seed, kValStream), "held-out stream maps");
  }
  Trainer trainer(config, std::move(train_rows), std::move(val_rows), &log);
  return trainer.run();
}

}  // namespace mapfw::train
