// The episode runner: greedy episodes run and aggregated.
#include <gtest/gtest.h>

#include "mapfw/core/generators.hpp"
#include "mapfw/eval/runner.hpp"

namespace mapfw::eval {
namespace {

TEST(Eval, GreedySolvesASingleAgentAndAggregates) {
  EvalConfig cfg;
  cfg.maps = generate_family("random", 6, 0);
  cfg.agents = {1, 4};
  cfg.seeds = {0, 1};
  cfg.solver = "greedy";
  cfg.threads = 2;
  cfg.batch_size = 3;
  const auto records = run_eval(cfg);
  ASSERT_EQ(records.size(), 24u);
  for (const auto& r : records) {
    EXPECT_TRUE(r.error.empty());
    // Braced: a gtest assertion expands to an if/else of its own.
    if (r.agents == 1) {
      EXPECT_EQ(r.metrics.csr, 1.0) << "a lone agent on its shortest path must arrive";
    }
  }
  const auto rows = aggregate(records);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].agents, 1);
  EXPECT_EQ(rows[0].episodes, 12);
  EXPECT_DOUBLE_EQ(rows[0].csr.mean, 1.0);
  const std::string table = format_table(rows);
  EXPECT_NE(table.find("greedy"), std::string::npos);
  // Same records regardless of threading.
  cfg.threads = 1;
  cfg.batch_size = 1;
  const auto serial = run_eval(cfg);
  for (size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(serial[i].metrics.soc, records[i].metrics.soc);
    EXPECT_EQ(serial[i].map_name, records[i].map_name);
  }
}

TEST(Eval, UnbuildableInstancesAreSkippedNotCrashed) {
  EvalConfig cfg;
  cfg.maps = {generate_puzzle(0)};
  cfg.agents = {100};
  const auto records = run_eval(cfg);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_FALSE(records[0].error.empty());
  EXPECT_EQ(aggregate(records)[0].skipped, 1);
}

TEST(Eval, UnknownSolverIsAClearError) {
  EvalConfig cfg;
  cfg.maps = {generate_puzzle(0)};
  cfg.agents = {2};
  cfg.solver = "no-such-solver";
  try {
    run_eval(cfg);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-solver"), std::string::npos);
  }
}

}  // namespace
}  // namespace mapfw::eval

namespace mapfw::eval {
namespace {

TEST(Eval, ExpertSolversAreRegisteredAndSolveEasyInstances) {
  if (!solver_exists("pibt")) GTEST_SKIP() << "built without the solvers layer";
  EvalConfig cfg;
  cfg.maps = generate_family("random", 4, 100);
  cfg.agents = {8};
  cfg.options.time_limit_ms = 200;
  for (const char* name : {"pibt", "lacam"}) {
    cfg.solver = name;
    for (const auto& r : run_eval(cfg)) EXPECT_EQ(r.metrics.csr, 1.0) << name << " on " << r.map_name;
  }
}

}  // namespace
}  // namespace mapfw::eval
