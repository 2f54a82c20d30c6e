#include "mapfw/worker/datagen_runner.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "mapfw/proto/security.hpp"
#include "mapfw/tokens/dataset.hpp"

namespace mapfw::worker {

DatagenOutput run_datagen_shard(const ShardWork& work, int64_t job_id, const std::string& scratch_dir) {
  const v1::JobSpec& spec = *work.spec;
  std::vector<tokens::DatasetTask> tasks;
  for (int64_t e = work.first_episode; e < work.first_episode + work.episode_count; ++e) {
    const auto key = proto::episode_key(spec, e);
    tasks.push_back({key.map, key.agents, key.seed});
  }
  // One folder per run: workers on one machine share the cache folder, and a
  // shard whose lease expired may still be running in one worker while
  // another (or another thread) runs it again; a shared name let each delete
  // or read the other's half-written file.
  static std::atomic<uint64_t> runs{0};
  const auto dir = std::filesystem::path(scratch_dir) /
                   ("job-" + std::to_string(job_id) + "-shard-" + std::to_string(work.shard_index) + "-pid-" +
                    std::to_string(::getpid()) + "-" + std::to_string(runs++));
  std::filesystem::remove_all(dir);  // a folder left by an earlier process with this pid is not reused
  struct Cleanup {
    std::filesystem::path dir;
    ~Cleanup() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  } cleanup{dir};
  tokens::GenerateOptions options;
  options.out_dir = dir.string();
  options.threads = 1;
  options.instances_per_shard = static_cast<int>(tasks.size());  // one file per service shard
  options.horizon = spec.horizon();
  if (spec.time_limit_ms() > 0) options.expert.time_ms = spec.time_limit_ms();
  const auto summary = tokens::generate_dataset(work.maps->maps, tasks, options);
  if (summary.shard_paths.size() != 1)
    throw std::runtime_error("dataset writer produced " + std::to_string(summary.shard_paths.size()) + " files, expected 1");
  DatagenOutput out;
  char name[64];
  std::snprintf(name, sizeof(name), "job-%lld-shard-%05d.mapfw", static_cast<long long>(job_id), work.shard_index);
  out.file_name = name;
  out.bytes = proto::read_file_bytes(summary.shard_paths.front());
  out.rows = static_cast<int64_t>(summary.rows);
  out.solved = static_cast<int64_t>(summary.solved);
  return out;
}

}  // namespace mapfw::worker
