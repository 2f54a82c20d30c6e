#include "mapfw/worker/datagen_runner.hpp"

#include <cstdio>

#include "mapfw/tokens/expert_data.hpp"

namespace mapfw::worker {

DatagenOutput run_datagen_shard(const ShardWork& work, int64_t job_id) {
  const v1::JobSpec& spec = *work.spec;
  std::vector<tokens::ExpertTask> tasks;
  for (int64_t e = work.first_episode; e < work.first_episode + work.episode_count; ++e) {
    const auto key = proto::episode_key(spec, e);
    tasks.push_back({key.map, key.agents, key.seed});
  }
  tokens::ExpertOptions expert;
  if (spec.time_limit_ms() > 0) expert.time_ms = spec.time_limit_ms();
  DatagenOutput out;
  char name[64];
  std::snprintf(name, sizeof(name), "job-%lld-shard-%05d.mapfw", static_cast<long long>(job_id), work.shard_index);
  out.file_name = name;
  // The shard is written straight into the bytes the worker sends: the same bytes as the
  // file `mapfw dataset` writes for these tasks (one group), without a scratch file to
  // write, read back and clean up, and nothing a second run of this shard could collide with.
  tokens::ShardWriter writer(&out.bytes);
  tokens::ShardSink sink(writer);
  DistanceCaches distances;  // the shard's episodes on one map share its tables
  tokens::generate_into(work.maps->maps, tasks, spec.horizon(), expert, distances, sink,
                        [&](const tokens::EpisodeRows& ep) {
                          if (!ep.ok()) return;
                          ++out.solved;
                          out.rows += static_cast<int64_t>(ep.rows.size());
                        });
  return out;
}

}  // namespace mapfw::worker
