#pragma once
// Runs one datagen shard: the shard's (map, agents, seed) instances solved by
// LaCAM* and turned into rows by the tokens layer's dataset generation, written
// in memory as one shard file whose bytes the worker streams to the coordinator.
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

// Nothing is written to disk: the file is built in `bytes` as it is generated.
DatagenOutput run_datagen_shard(const ShardWork& work, int64_t job_id);

}  // namespace mapfw::worker
