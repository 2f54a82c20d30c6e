#include "mapfw/core/episode_grid.hpp"

#include <initializer_list>
#include <limits>

namespace mapfw {

int64_t EpisodeGrid::count() const {
  int64_t n = 1;
  for (int64_t f : {maps, agents, seeds, solvers})
    if (__builtin_mul_overflow(n, f, &n)) return std::numeric_limits<int64_t>::max();
  return n;
}

EpisodePlace EpisodeGrid::at(int64_t index) const {
  EpisodePlace p;
  p.solver = index % solvers;
  index /= solvers;
  p.seed = index % seeds;
  index /= seeds;
  p.agent = index % agents;
  p.map = index / agents;
  return p;
}

int64_t EpisodeGrid::index(const EpisodePlace& p) const { return ((p.map * agents + p.agent) * seeds + p.seed) * solvers + p.solver; }

}  // namespace mapfw
