#pragma once
// The one conversion between the protocol's result row (v1::EpisodeRow) and the eval
// layer's episode record (eval::SuiteRecord / EpisodeRecord), both ways: a worker turns the
// records its runner returns into rows; the readers of rows (`mapfw results`, `mapfw eval
// --workers`, `mapfw report --db`) turn them back into records. Library mapfw_proto_results (its own
// target, so the coordinator and the store, which never see a record, do not link eval).
//
// What travels: solver, model_hash, family, map_name, map_hash (16 hex digits on the wire),
// agents, seed, instance_scheme and every metric (csr, isr, soc, makespan, steps, wall_ms).
// What a row carries beyond a record: episode_index and shard_index (its place in the job).
// What cannot travel in a row, and where it comes from instead:
//   - max_steps: the job's horizon (JobSpec.horizon), given to to_suite_record;
//   - suite: the job's name, given to to_suite_record;
//   - error: a record with an error is never a row (the worker fails the shard instead).
#include <cstdint>
#include <string>
#include <vector>

#include "mapfw/eval/episode_results.hpp"
#include "mapfw/v1/service.pb.h"

namespace mapfw::proto {

// Throws std::invalid_argument when the record has an error: such an episode did not run.
v1::EpisodeRow to_episode_row(const eval::SuiteRecord& record, int64_t episode_index, int32_t shard_index);

// `max_steps` is the job's horizon and `suite` its name (rows repeat neither). A row without
// instance_scheme (a worker older than the field) gets kLegacyInstanceScheme.
eval::EpisodeRecord to_episode_record(const v1::EpisodeRow& row, int max_steps);
eval::SuiteRecord to_suite_record(const v1::EpisodeRow& row, const std::string& suite, int max_steps);
// to_suite_record of every row, in order.
std::vector<eval::SuiteRecord> to_suite_records(const std::vector<v1::EpisodeRow>& rows, const std::string& suite,
                                                int max_steps);

}  // namespace mapfw::proto
