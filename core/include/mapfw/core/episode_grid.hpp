#pragma once
// The one numbering of a grid of episodes, map x agent count x seed x solver, shared by
// the service's jobs (proto's episode_key, the worker's shards, the client's reordering)
// and dataset generation (tokens' plan_tasks, one solver). The solver varies fastest and
// the map slowest: index = ((map * agents + agent) * seeds + seed) * solvers + solver,
// each axis counted by position, so consecutive episodes share a map. (An in-process
// `mapfw eval` runs its one solver's episodes agents-outermost instead, to finish a table
// row at a time; client::in_eval_order maps this numbering onto that order.)
#include <cstdint>

namespace mapfw {

// Positions on each axis, not values: `agent` indexes the agent counts, `seed` the seeds.
struct EpisodePlace {
  int64_t map = 0, agent = 0, seed = 0, solver = 0;
};

struct EpisodeGrid {
  int64_t maps = 0, agents = 0, seeds = 0, solvers = 1;  // sizes of the axes

  // Episodes in the grid, saturating at INT64_MAX: too many, never negative.
  int64_t count() const;
  // The place of episode `index` (0 <= index < count()).
  EpisodePlace at(int64_t index) const;
  // The inverse of at().
  int64_t index(const EpisodePlace& place) const;
};

}  // namespace mapfw
