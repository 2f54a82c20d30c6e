// The episode numbering: solver fastest, map slowest; at() and index() inverse; the count
// saturates instead of overflowing.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "mapfw/core/episode_grid.hpp"

namespace mapfw {
namespace {

TEST(EpisodeGrid, SolverFastestMapSlowest) {
  const EpisodeGrid grid{3, 2, 4, 5};
  ASSERT_EQ(grid.count(), 120);
  int64_t i = 0;
  for (int64_t m = 0; m < 3; ++m)
    for (int64_t a = 0; a < 2; ++a)
      for (int64_t s = 0; s < 4; ++s)
        for (int64_t v = 0; v < 5; ++v, ++i) {
          const EpisodePlace p = grid.at(i);
          EXPECT_EQ(p.map, m);
          EXPECT_EQ(p.agent, a);
          EXPECT_EQ(p.seed, s);
          EXPECT_EQ(p.solver, v);
          EXPECT_EQ(grid.index(p), i);
        }
}

TEST(EpisodeGrid, OneSolverIsMapAgentsSeed) {
  const EpisodeGrid grid{2, 3, 2};  // solvers defaults to 1
  EXPECT_EQ(grid.count(), 12);
  const EpisodePlace p = grid.at(7);  // map 1, agent 0, seed 1
  EXPECT_EQ(p.map, 1);
  EXPECT_EQ(p.agent, 0);
  EXPECT_EQ(p.seed, 1);
  EXPECT_EQ(p.solver, 0);
}

TEST(EpisodeGrid, CountSaturatesAndAnEmptyAxisHasNoEpisodes) {
  const int64_t big = int64_t{1} << 40;
  EXPECT_EQ((EpisodeGrid{big, big, 1, 1}.count()), std::numeric_limits<int64_t>::max());
  EXPECT_EQ((EpisodeGrid{big, 0, big, big}.count()), 0);
  EXPECT_EQ((EpisodeGrid{5, 2, 0, 1}.count()), 0);
}

}  // namespace
}  // namespace mapfw
