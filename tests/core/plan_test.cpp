#include <gtest/gtest.h>

#include <sstream>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/plan.hpp"
#include "test_util.hpp"

namespace mapfw {
namespace {

using K = Violation::Kind;

struct PlanFixture : ::testing::Test {
  Grid g = test::grid_of({"....", ".#..", "...."});
  CellId at(int r, int c) const { return g.id(r, c); }
};

TEST_F(PlanFixture, ValidPlanAndCost) {
  Instance inst{{at(0, 0), at(0, 3)}, {at(0, 2), at(2, 3)}};
  Solution sol = {{at(0, 0), at(0, 3)}, {at(0, 1), at(1, 3)}, {at(0, 2), at(2, 3)}, {at(0, 2), at(2, 3)}};
  EXPECT_TRUE(validate_solution(g, inst, sol).empty());
  const PlanCost c = plan_cost(inst, sol);
  EXPECT_EQ(c.soc, 4);
  EXPECT_EQ(c.makespan, 2);
  EXPECT_EQ(c.sum_of_loss, 4);
}

TEST_F(PlanFixture, EveryViolationKindIsReported) {
  Instance inst{{at(0, 0), at(0, 1)}, {at(0, 1), at(0, 0)}};
  auto kinds = [&](const Solution& s) {
    std::vector<K> k;
    for (const auto& v : validate_solution(g, inst, s)) k.push_back(v.kind);
    return k;
  };
  auto has = [](const std::vector<K>& ks, K k) { return std::find(ks.begin(), ks.end(), k) != ks.end(); };
  EXPECT_TRUE(has(kinds({{at(0, 0), at(0, 1)}, {at(0, 1), at(0, 0)}}), K::SwapConflict));
  EXPECT_TRUE(has(kinds({{at(0, 0), at(0, 1)}, {at(0, 1), at(0, 1)}, {at(0, 1), at(0, 0)}}), K::VertexConflict));
  EXPECT_TRUE(has(kinds({{at(0, 0), at(0, 1)}, {at(2, 2), at(0, 0)}}), K::NotAdjacent));
  EXPECT_TRUE(has(kinds({{at(1, 0), at(0, 1)}, {at(0, 1), at(0, 0)}}), K::StartMismatch));
  EXPECT_TRUE(has(kinds({{at(0, 0), at(0, 1)}, {at(0, 0), at(0, 2)}}), K::GoalMismatch));
  EXPECT_TRUE(has(kinds({{at(0, 0), at(0, 1)}, {at(1, 1), at(0, 0)}}), K::Obstacle));
  EXPECT_TRUE(has(kinds({}), K::Empty));
  const auto v = validate_solution(g, inst, {{at(0, 0), at(0, 1)}, {at(0, 1), at(0, 0)}});
  ASSERT_FALSE(v.empty());
  EXPECT_NE(v[0].message.find("t=1"), std::string::npos) << v[0].message;
}

TEST_F(PlanFixture, LacamAndJsonFormatsRoundTrip) {
  Solution sol = {{at(0, 0), at(0, 3)}, {at(0, 1), at(1, 3)}, {at(0, 2), at(2, 3)}};
  std::ostringstream out;
  write_lacam_plan(g, sol, out, {{{"agents", "2"}, {"solver", "test"}}});
  EXPECT_NE(out.str().find("1:(1,0),(3,1),"), std::string::npos) << out.str();
  std::istringstream in(out.str());
  EXPECT_EQ(parse_plan(g, in, "input.txt"), sol);
  std::istringstream json("[[[0,0],[0,1],[0,2]], [[0,3],[1,3],[2,3]]]");
  EXPECT_EQ(parse_plan(g, json, "input.txt"), sol);
  std::istringstream bad("solution=\n0:(0,0),(9,9),\n");
  EXPECT_THROW(parse_plan(g, bad, "input.txt"), InputError);
  std::istringstream ragged("[[[0,0]], [[0,3],[1,3]]");
  EXPECT_THROW(parse_plan(g, ragged, "input.txt"), InputError);
}

}  // namespace
}  // namespace mapfw
