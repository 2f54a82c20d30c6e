// `mapfw solve --stats` run for real: the search statistics in the JSON object (per worker, and the
// best plan's improvements ending at the SoC printed beside them), as lines on stderr without
// --json, and absent without --stats.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.hpp"

namespace mapfw::test {
namespace {

using nlohmann::json;

const std::string kInstance = "solve --family mazes --seed 3 --agents 16 --solver lacam --time-limit-ms 300 --cpu-clock";

TEST(Solve, StatsAreInTheJsonObjectWhenAsked) {
  const auto r = run_mapfw_split(kInstance + " --json --stats");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json j = json::parse(r.out);
  ASSERT_TRUE(j.contains("stats")) << r.out;
  const json& workers = j["stats"]["workers"];
  ASSERT_EQ(workers.size(), 1u) << r.out;
  EXPECT_EQ(workers[0]["iterations"], j["iterations"]);
  EXPECT_TRUE(workers[0]["weights"].contains("kinds"));
  const json& improvements = j["stats"]["improvements"];
  ASSERT_FALSE(improvements.empty()) << r.out;
  EXPECT_EQ(improvements.back()[0], j["soc"]);
  EXPECT_EQ(improvements.front()[1], j["time_first_ms"]);
  EXPECT_EQ(improvements.front()[2], "search");

  const auto plain = run_mapfw_split(kInstance + " --json");
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_FALSE(json::parse(plain.out).contains("stats")) << plain.out;
}

TEST(Solve, StatsAreLinesOnStderrWithoutJson) {
  const auto r = run_mapfw_split(kInstance + " --stats");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("lacam worker 0: guidance "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("  weights: kinds"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("best plan: "), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("solved"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace mapfw::test
