// Result grouping and output formats of `mapfw results`.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "mapfw/client/results_table.hpp"

namespace {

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
  const auto groups = mapfw::client::group_results(sample_rows());
  ASSERT_EQ(groups.size(), 4u);
  EXPECT_EQ(groups[0].family, "mazes");
  EXPECT_EQ(groups[2].family, "random");
  EXPECT_EQ(groups[2].agents, 8);
  EXPECT_EQ(groups[2].episodes, 2);
  EXPECT_DOUBLE_EQ(groups[2].csr.mean, 0.5);
  const std::string table = mapfw::client::format_table(groups);
  EXPECT_NE(table.find("0.500 ± "), std::string::npos);
}

TEST(ResultsTable, CsvAndJsonCarryEveryRow) {
  const auto rows = sample_rows();
  const std::string csv = mapfw::client::rows_csv(rows);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  EXPECT_NE(csv.find("\"m,1\""), std::string::npos);
  const auto json = nlohmann::json::parse(mapfw::client::rows_json(rows));
  ASSERT_EQ(json.size(), 6u);
  EXPECT_EQ(json[5]["soc"], 50);
  const auto summary = nlohmann::json::parse(mapfw::client::groups_json(mapfw::client::group_results(rows)));
  EXPECT_EQ(summary.size(), 4u);
}

}  // namespace
