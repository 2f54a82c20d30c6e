#pragma once
// A MAPF instance: one start and one goal per agent.
#include <cstdint>
#include <string>
#include <vector>

#include "mapfw/core/map_spec.hpp"
#include "mapfw/core/scen_io.hpp"

namespace mapfw {

struct Instance {
  std::vector<CellId> starts, goals;
  int size() const { return static_cast<int>(starts.size()); }
};

// POGEMA's placement (reference/pogema.md §1.7): one seeded shuffle of the free
// cells; each start/goal pair lies in one 4-connected component; starts
// distinct, goals distinct, no start equals a goal; nested by seed (the first k
// agents of the n-agent instance are the k-agent instance).
Instance sample_instance(const Grid& grid, int agents, uint64_t seed);
// `@`/`$` pools: both pools shuffled by seed, first `agents` of each.
Instance sample_from_pools(const MapSpec& map, int agents, uint64_t seed);
// Whatever the map defines: fixed letters, pools, or free sampling.
Instance make_instance(const MapSpec& map, int agents, uint64_t seed);
// The first `agents` rows of a scenario; `source` names the file for errors.
Instance instance_from_scen(const Grid& grid, const std::vector<ScenEntry>& scen, int agents,
                            const std::string& source);
// Throws InputError (naming `source` and the agent) unless the instance is
// well formed on the grid: free cells, distinct starts, distinct goals, each
// goal reachable from its start.
void check_instance(const Grid& grid, const Instance& inst, const std::string& source);
// Scenario rows for an instance (bucket 0, optimal length = BFS distance).
std::vector<ScenEntry> instance_to_scen(const Grid& grid, const Instance& inst, const std::string& map_file);

}  // namespace mapfw
