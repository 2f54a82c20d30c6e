#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "mapfw/report/paired.hpp"

namespace mapfw::report {
namespace {

eval::SuiteRecord episode(const std::string& family, const std::string& solver, const std::string& model,
                          uint64_t map_hash, int agents, double isr, double csr) {
  eval::SuiteRecord r;
  r.suite = "s";
  r.family = family;
  r.episode.solver = solver;
  r.episode.model_hash = model;
  r.episode.map_name = "map-" + std::to_string(map_hash);
  r.episode.map_hash = map_hash;
  r.episode.agents = agents;
  r.episode.seed = 0;
  r.episode.max_steps = 128;
  r.episode.metrics.isr = isr;
  r.episode.metrics.csr = csr;
  return r;
}

TEST(Paired, MeansOfThePerEpisodeDifferencesWithTheirInterval) {
  // Four maps; B is A minus 0.25 on three and equal on one: a difference with spread 0.125.
  std::vector<eval::SuiteRecord> rows;
  const double a[] = {1.0, 0.75, 0.5, 0.25}, b[] = {0.75, 0.5, 0.25, 0.25};
  for (int m = 0; m < 4; ++m) {
    rows.push_back(episode("random", "slow", "", 10 + m, 16, a[m], a[m] == 1.0 ? 1.0 : 0.0));
    rows.push_back(episode("random", "fast", "", 10 + m, 16, b[m], 0.0));
  }
  const auto cells = compare_paired(rows, "slow", "fast");
  ASSERT_EQ(cells.size(), 1u);
  const PairedCell& c = cells[0];
  EXPECT_EQ(c.family, "random");
  EXPECT_EQ(c.agents, 16);
  EXPECT_EQ(c.isr_diff.n, 4);
  EXPECT_DOUBLE_EQ(c.isr_diff.mean, 0.1875);
  // sd of {0.25, 0.25, 0.25, 0}: sqrt(3 * 0.0625^2 + 0.1875^2) / sqrt(3) = 0.125.
  EXPECT_NEAR(c.isr_diff.ci95, 1.96 * 0.125 / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.isr_a, 0.625);
  EXPECT_DOUBLE_EQ(c.isr_b, 0.4375);
  EXPECT_DOUBLE_EQ(c.csr_diff.mean, 0.25);
  EXPECT_EQ(c.a_better, 3);
  EXPECT_EQ(c.equal, 1);
  EXPECT_EQ(c.b_better, 0);
  EXPECT_EQ(c.unpaired, 0);
  // The other way round the signs flip and the wins swap.
  const auto back = compare_paired(rows, "fast", "slow");
  EXPECT_DOUBLE_EQ(back[0].isr_diff.mean, -0.1875);
  EXPECT_EQ(back[0].b_better, 3);
}

TEST(Paired, PairsOnlyTheSameInstanceAndCountsTheRest) {
  std::vector<eval::SuiteRecord> rows = {
      episode("random", "a", "", 1, 8, 1.0, 1.0), episode("random", "b", "", 1, 8, 0.5, 0.0),
      episode("random", "a", "", 2, 8, 1.0, 1.0),                                  // B never ran map 2
      episode("random", "b", "", 3, 8, 0.0, 0.0),                                  // A never ran map 3
      episode("random", "a", "", 1, 16, 0.5, 0.0), episode("random", "b", "", 1, 16, 0.5, 0.0),
      episode("mazes", "b", "", 1, 8, 0.5, 0.0), episode("mazes", "a", "", 1, 8, 0.25, 0.0),
      episode("mazes", "pibt", "", 1, 8, 1.0, 1.0)};                               // neither side
  auto skipped = episode("mazes", "a", "", 4, 8, 0.0, 0.0);
  skipped.episode.error = "skipped";
  rows.push_back(skipped);
  rows.push_back(episode("mazes", "b", "", 4, 8, 0.0, 0.0));
  const auto cells = compare_paired(rows, "a", "b");
  ASSERT_EQ(cells.size(), 3u);  // families in order of appearance, then agents
  EXPECT_EQ(cells[0].family, "random");
  EXPECT_EQ(cells[0].agents, 8);
  EXPECT_EQ(cells[0].isr_diff.n, 1);
  EXPECT_EQ(cells[0].unpaired, 2);
  EXPECT_DOUBLE_EQ(cells[0].isr_diff.mean, 0.5);
  EXPECT_EQ(cells[1].agents, 16);
  EXPECT_EQ(cells[1].equal, 1);
  EXPECT_EQ(cells[2].family, "mazes");
  EXPECT_EQ(cells[2].isr_diff.n, 1);
  EXPECT_EQ(cells[2].unpaired, 1);  // the skipped episode and its partner count once, from A's side
  EXPECT_DOUBLE_EQ(cells[2].isr_diff.mean, -0.25);
  EXPECT_EQ(paired_csv_header(),
            "a,b,family,agents,pairs,unpaired,isr_a,isr_b,isr_diff,isr_diff_ci95,csr_a,csr_b,csr_diff,csr_diff_ci95,"
            "a_better,equal,b_better\n");
  const std::string csv = paired_csv(cells, "a", "b,c");
  EXPECT_EQ(csv.substr(0, csv.find('\n') + 1), "a,\"b,c\",random,8,1,2,1,0.5,0.5,0,1,0,1,0,1,0,0\n") << csv;
  const std::string table = paired_table(cells, "a", "b");
  EXPECT_NE(table.find("+0.500 ± 0.000"), std::string::npos) << table;
  EXPECT_NE(table.find("(2 unpaired)"), std::string::npos) << table;
}

TEST(Paired, OneSolverOnTwoModelsIsComparedByItsLabels) {
  const std::string m1(64, '1'), m2(64, '2');
  std::vector<eval::SuiteRecord> rows = {episode("warehouse", "mapfw-fast", m1, 7, 32, 0.75, 0.0),
                                         episode("warehouse", "mapfw-fast", m2, 7, 32, 0.5, 0.0)};
  const auto cells = compare_paired(rows, "mapfw-fast @22222222", "mapfw-fast @11111111");
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_DOUBLE_EQ(cells[0].isr_diff.mean, -0.25);
  try {
    compare_paired(rows, "mapfw-fast", "mapfw-fast @11111111");
    FAIL() << "the plain name is ambiguous here and has no episodes";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no episode of 'mapfw-fast'"), std::string::npos) << what;
    EXPECT_NE(what.find("'mapfw-fast @11111111'"), std::string::npos) << what;  // the labels that exist
  }
}

TEST(Paired, RefusesTheSameLabelTwiceAndADuplicatedEpisode) {
  std::vector<eval::SuiteRecord> rows = {episode("random", "a", "", 1, 8, 1.0, 1.0),
                                         episode("random", "b", "", 1, 8, 1.0, 1.0)};
  EXPECT_THROW(compare_paired(rows, "a", "a"), std::invalid_argument);
  rows.push_back(episode("random", "a", "", 1, 8, 0.5, 0.0));
  try {
    compare_paired(rows, "a", "b");
    FAIL() << "a results file given twice must not count its episodes twice";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ran one episode twice"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mapfw::report
