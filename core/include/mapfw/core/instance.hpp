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

// Which draws decide a seeded instance; every episode row names it, so results
// of different schemes are never compared or averaged together. Rows without
// the field predate the switch and used kLegacyInstanceScheme (our own
// xoshiro256** shuffle, same properties, other cells).
inline constexpr const char* kInstanceScheme = "pogema-numpy";
inline constexpr const char* kLegacyInstanceScheme = "mapfw-xoshiro";

// POGEMA's placement (reference/pogema.md §1.7), bit for bit: the free cells in
// row-major order shuffled by numpy's default_rng(seed), then its placing walk.
// Each start/goal pair lies in one 4-connected component; starts distinct,
// goals distinct, no start equals a goal; nested by seed (the first k agents of
// the n-agent instance are the k-agent instance). What POGEMA cannot place
// throws std::invalid_argument naming `map_name`, the agents and the seed.
Instance sample_instance(const Grid& grid, int agents, uint64_t seed, const std::string& map_name = "(unnamed)");
// `@`/`$` pools as POGEMA draws them: one default_rng(seed) shuffles the start
// pool, then the target pool; the first `agents` of each.
Instance sample_from_pools(const MapSpec& map, int agents, uint64_t seed);
// Whatever the map defines: fixed letters, pools, or free sampling. The one
// entry point for every instance that comes from a seed.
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
