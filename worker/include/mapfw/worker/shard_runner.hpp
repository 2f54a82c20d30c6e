#pragma once
// Runs the episodes of one eval shard with the eval layer's runner (the code
// path of `mapfw eval`), so a service result equals an in-process one.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mapfw/proto/job_spec.hpp"

namespace mapfw::worker {

// Where a model with a given sha256 lies on this machine (fetched on demand).
using ModelLocator = std::function<std::string(const std::string& sha256)>;

struct ShardWork {
  const v1::JobSpec* spec = nullptr;  // after proto::with_defaults (its budget is time_limit_ms)
  const proto::JobMaps* maps = nullptr;
  int64_t first_episode = 0;
  int32_t episode_count = 0;
  int32_t shard_index = 0;
};

// One row per episode, in episode order. Stops early (returning what it has)
// when `abort` becomes true between batches; pause_ms sleeps after each episode
// (emulates slow solvers for demos and fault drills).
std::vector<v1::EpisodeRow> run_eval_shard(const ShardWork& work, const ModelLocator& models,
                                           const std::atomic<bool>* abort = nullptr, int pause_ms = 0);

// Every episode of a job in this process (the reference the service is checked against).
std::vector<v1::EpisodeRow> run_eval_job(const v1::JobSpec& spec, const ModelLocator& models = {});

}  // namespace mapfw::worker
