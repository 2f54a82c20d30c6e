// Result grouping and output formats of `mapfw results`.
#include <gtest/gtest.h>

#include <sstream>

#include <nlohmann/json.hpp>

#include "mapfw/client/episode_rows.hpp"
#include "mapfw/client/results_table.hpp"
#include "mapfw/eval/runner.hpp"
#include "mapfw/proto/episode_row.hpp"
#include "mapfw/report/results.hpp"

namespace {

// `mapfw results`' grouping: the rows as records, the report layer's summaries by family.
std::vector<mapfw::report::FamilySummary> group_results(const std::vector<mapfw::v1::EpisodeRow>& rows) {
  return mapfw::report::summarize_by_family(mapfw::proto::to_suite_records(rows, "", 0));
}

std::vector<mapfw::v1::EpisodeRow> sample_rows() {
  std::vector<mapfw::v1::EpisodeRow> rows;
  for (int i = 0; i < 6; ++i) {
    auto& r = rows.emplace_back();
    r.set_episode_index(i);
    r.set_family(i < 4 ? "random" : "mazes");
    r.set_solver("pibt");
    r.set_agents(i % 2 ? 16 : 8);
    r.set_csr(i == 0 ? 0.0 : 1.0);
    r.set_isr(0.5);
    r.set_soc(10 * i);
    r.set_map_name("m,1");  // a comma: CSV must quote it
  }
  return rows;
}

TEST(ResultsTable, GroupsByFamilySolverAndAgents) {
  const auto groups = group_results(sample_rows());
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].family, "mazes");
  ASSERT_EQ(groups[1].family, "random");
  ASSERT_EQ(groups[1].rows.size(), 2u);
  EXPECT_EQ(groups[1].rows[0].agents, 8);
  EXPECT_EQ(groups[1].rows[0].episodes, 2);
  EXPECT_DOUBLE_EQ(groups[1].rows[0].csr.mean, 0.5);
  const std::string table = mapfw::report::summary_table(groups);
  EXPECT_NE(table.find("0.500 ± "), std::string::npos);
}

// Rows named by the old FNV-1a checksum are reported (a query by SHA-256 would
// miss them), rows named by a SHA-256 and rows without a model are not.
TEST(ResultsTable, WarnsAboutRowsNotNamedBySha256) {
  auto rows = sample_rows();
  const std::string sha256(64, 'a');
  rows[0].set_model_hash(sha256);
  EXPECT_EQ(mapfw::client::model_name_warning(rows), "");
  rows[1].set_model_hash("63935599b7a5ec02");
  rows[2].set_model_hash("63935599b7a5ec02");
  rows[3].set_model_hash(std::string(64, 'A'));  // not what sha256sum prints
  const std::string warning = mapfw::client::model_name_warning(rows);
  EXPECT_NE(warning.find("3 row(s)"), std::string::npos) << warning;
  EXPECT_NE(warning.find("63935599b7a5ec02 (2)"), std::string::npos) << warning;
  EXPECT_NE(warning.find(std::string(64, 'A') + " (1)"), std::string::npos) << warning;
  EXPECT_EQ(warning.find(sha256), std::string::npos) << warning;
}

TEST(ResultsTable, CsvAndJsonCarryEveryRow) {
  const auto rows = sample_rows();
  const std::string csv = mapfw::client::rows_csv(rows);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  EXPECT_NE(csv.find("\"m,1\""), std::string::npos);
  const auto json = nlohmann::json::parse(mapfw::client::rows_json(rows));
  ASSERT_EQ(json.size(), 6u);
  EXPECT_EQ(json[5]["soc"], 50);
  // One spelling per number: each row's csr, isr and wall_ms read the same in the CSV as in the JSON.
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);  // the header
  for (size_t i = 0; std::getline(lines, line); ++i) {
    std::vector<std::string> f;
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) f.push_back(c);
    if (f.size() != 16) continue;  // the row whose quoted map name holds a comma
    EXPECT_EQ(f[9], json[i]["csr"].dump()) << line;
    EXPECT_EQ(f[10], json[i]["isr"].dump()) << line;
    EXPECT_EQ(f[14], json[i]["wall_ms"].dump()) << line;
  }
  const auto summary = nlohmann::json::parse(mapfw::report::summary_json(group_results(rows)));
  EXPECT_EQ(summary.size(), 4u);
  // The summary CSV is the report's: one line per family x solver x agents.
  const std::string groups = mapfw::report::summary_csv(group_results(rows));
  EXPECT_EQ(groups.rfind("family,solver,agents,episodes,skipped,csr", 0), 0u) << groups;
  EXPECT_EQ(std::count(groups.begin(), groups.end(), '\n'), 5);
}

// The service's table and the in-process eval's come from one aggregation:
// the same rows give eval::aggregate's numbers.
TEST(ResultsTable, GroupsEqualEvalAggregate) {
  const auto rows = sample_rows();
  std::vector<mapfw::eval::EpisodeRecord> random;
  for (const auto& r : rows)
    if (r.family() == "random") random.push_back(mapfw::proto::to_episode_record(r, 64));
  const auto expected = mapfw::eval::aggregate(random);
  const auto groups = group_results(rows);
  ASSERT_EQ(groups[1].rows.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(groups[1].rows[i].agents, expected[i].agents);
    EXPECT_DOUBLE_EQ(groups[1].rows[i].soc.mean, expected[i].soc.mean);
    EXPECT_DOUBLE_EQ(groups[1].rows[i].csr.ci95, expected[i].csr.ci95);
  }
}

TEST(ResultsTable, RowsBackInTheInProcessEvalOrder) {
  mapfw::v1::JobSpec spec;
  for (int a : {8, 16}) spec.add_agents(a);
  for (int s : {0, 1}) spec.add_seeds(s);
  spec.add_solvers()->set_name("pibt");
  spec.add_solvers()->set_name("greedy");
  // 2 maps x 2 agents x 2 seeds x 2 solvers = 16 episodes, given in protocol order.
  std::vector<mapfw::v1::EpisodeRow> rows(16);
  for (int i = 0; i < 16; ++i) rows[i].set_episode_index(i);
  const auto ordered = mapfw::client::in_eval_order(spec, rows);
  std::vector<int64_t> got;
  for (const auto& r : ordered) got.push_back(r.episode_index());
  // pibt: (agents 8: map0 s0,s1, map1 s0,s1), (agents 16: ...); then greedy.
  const std::vector<int64_t> expected = {0, 2, 8, 10, 4, 6, 12, 14, 1, 3, 9, 11, 5, 7, 13, 15};
  EXPECT_EQ(got, expected);
}

}  // namespace
