#pragma once
// Runs one datagen shard: the shard's (map, agents, seed) instances solved by
// LaCAM* and turned into rows by the tokens layer's dataset writer, as one
// shard file whose bytes the worker streams to the coordinator.
#include <atomic>
#include <cstdint>
#include <string>

#include "mapfw/worker/shard_runner.hpp"

namespace mapfw::worker {

struct DatagenOutput {
  std::string file_name;  // e.g. "job-3-shard-00012.mapfw"
  std::string bytes;      // the whole shard file
  int64_t rows = 0;       // (o_t, o_{t+1}, a_t) samples in it
  int64_t solved = 0;     // instances that gave rows
};

// `scratch_dir` holds the file while it is written.
DatagenOutput run_datagen_shard(const ShardWork& work, int64_t job_id, const std::string& scratch_dir);

}  // namespace mapfw::worker
