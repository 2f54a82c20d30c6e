#pragma once
// `mapfw eval`'s runs as eval job specs, for the embedded coordinator and a running one alike.
#include <cstdint>
#include <string>
#include <vector>

#include "mapfw/core/map_spec.hpp"
#include "mapfw/v1/service.pb.h"

namespace mapfw::client {

// What `mapfw eval` knows about a run, as a job spec: the maps travel with the
// job as one maps.yaml (so generated, MovingAI and POGEMA maps all work), and
// the episodes are the same (map, agents, seed) runs as eval::run_eval's.
struct EvalJob {
  std::string name = "eval";
  std::string family = "custom";  // results label
  std::vector<MapSpec> maps;
  std::vector<int> agents;
  std::vector<uint64_t> seeds = {0};
  std::vector<std::string> solvers;
  int horizon = 128;
  bool finish = false;      // on_target = finish
  int time_limit_ms = 0;    // 0: the solvers' default
  std::string precision;    // MAPF-World solvers' matrix products: "" (fp32), "fp32", "bf16", "int8"
  int shard_size = 16;
};
v1::JobSpec make_eval_spec(const EvalJob& job);

}  // namespace mapfw::client
