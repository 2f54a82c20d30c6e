// The episode runner: greedy episodes run and aggregated.
#include <gtest/gtest.h>

#include <algorithm>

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

// Progress comes after every simulator step of a batch, not only when its episodes end: one batch
// of four episodes reports after each of its steps but the last, and once at its end (in place of
// its last step), and its share of work is what the episodes' step counts make it.
TEST(EvalProgress, ABatchReportsEveryStepWithItsShareOfTheWork) {
  EvalConfig cfg;
  cfg.maps = generate_family("random", 2, 0);
  cfg.agents = {8};
  cfg.seeds = {0, 1};
  cfg.sim.max_steps = 40;
  cfg.solver = "greedy";
  cfg.threads = 1;
  cfg.batch_size = 4;  // the whole run in one batch
  std::vector<RunProgress> calls;
  const auto records = run_eval(cfg, [&](const RunProgress& p) { calls.push_back(p); });
  ASSERT_EQ(records.size(), 4u);
  int batch_steps = 0;
  for (const auto& r : records) batch_steps = std::max(batch_steps, r.metrics.steps);
  ASSERT_GT(batch_steps, 1) << "the batch runs more than one step";
  ASSERT_EQ(calls.size(), static_cast<size_t>(batch_steps));
  const double horizon = cfg.sim.max_steps;
  for (int s = 1; s < batch_steps; ++s) {
    const RunProgress& p = calls[static_cast<size_t>(s - 1)];
    EXPECT_EQ(p.done, 0u) << "no episode is handed over before its batch ends";
    EXPECT_EQ(p.total, 4u);
    // An episode that took k steps is done after step k: it counts its whole horizon from then.
    double steps = 0;
    for (const auto& r : records) steps += r.metrics.steps <= s ? horizon : s;
    EXPECT_DOUBLE_EQ(p.work, steps / (4 * horizon)) << "after step " << s;
  }
  EXPECT_EQ(calls.back().done, 4u);
  EXPECT_DOUBLE_EQ(calls.back().work, 1.0);
}

// With several threads, each with its running batch, the share of work only grows and ends at 1.
TEST(EvalProgress, WorkGrowsAcrossThreadsAndEndsWhole) {
  EvalConfig cfg;
  cfg.maps = generate_family("random", 3, 5);
  cfg.agents = {4, 8};
  cfg.seeds = {0, 1};
  cfg.sim.max_steps = 32;
  cfg.solver = "greedy";
  cfg.threads = 2;
  cfg.batch_size = 2;
  std::vector<RunProgress> calls;
  run_eval(cfg, [&](const RunProgress& p) { calls.push_back(p); });
  ASSERT_FALSE(calls.empty());
  for (size_t k = 1; k < calls.size(); ++k) {
    EXPECT_GE(calls[k].work, calls[k - 1].work) << "call " << k;
    EXPECT_GE(calls[k].done, calls[k - 1].done) << "call " << k;
  }
  EXPECT_EQ(calls.back().done, 12u);
  EXPECT_EQ(calls.back().total, 12u);
  EXPECT_DOUBLE_EQ(calls.back().work, 1.0);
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
