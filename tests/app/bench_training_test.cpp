// `mapfw bench training` run for real on tiny budgets: its JSON lines, table, per-instance lines and
// --raw file agree with each other; failed and unsolved runs are reported and fail the command;
// bad options name the option.
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace mapfw::test {
namespace {

using nlohmann::json;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// "| a | b | c |" -> {"a", "b", "c"}
std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line.substr(1));
  for (std::string cell; std::getline(in, cell, '|');) {
    const auto b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  return out;
}

long number(std::string text) {
  std::erase(text, ',');
  return std::stol(text);
}

// A stand-in for a mapfw binary: a shell script that prints `stdout_text` and exits with `code`.
std::string fake_binary(const TempDir& dir, const std::string& name, const std::string& stdout_text, int code) {
  const std::string path = dir.write(name, "#!/bin/sh\necho '" + stdout_text + "'\nexit " + std::to_string(code) + "\n");
  chmod(path.c_str(), 0755);
  return path;
}

TEST(BenchTraining, ShortRealRunIsConsistentAcrossJsonTableAndPerInstanceLines) {
  TempDir dir;
  const std::string raw = dir.file("runs.jsonl");
  // The same build under two names: two rows, the second compared with the first.
  const auto r = run_mapfw_split("bench training --binary a=" + mapfw_binary() + " --binary b=" + mapfw_binary() +
                                 " --seeds 0-1 --agents 8 --budgets 5,20 --families random --per-instance --raw " + raw);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("[8/8]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ETA"), std::string::npos) << r.err;

  std::map<std::string, json> rows;                    // binary -> JSON row
  std::map<std::string, std::vector<std::string>> table;  // binary -> summary table cells
  std::map<std::string, long> per_instance_short, per_instance_long;
  int per_instance_lines = 0;
  for (const auto& line : lines_of(r.out)) {
    if (line.starts_with("{")) {
      const json j = json::parse(line);
      rows[j.at("binary").get<std::string>()] = j;
    } else if (line.starts_with("| a |") || line.starts_with("| b |")) {
      const auto c = cells(line);
      if (c.size() == 9 && c[1] == "random") table[c[0]] = c;
      if (c.size() == 6) {  // binary, family, seed, SoC short, SoC long, excess
        ++per_instance_lines;
        per_instance_short[c[0]] += std::stol(c[3]);
        per_instance_long[c[0]] += std::stol(c[4]);
      }
    }
  }
  ASSERT_EQ(rows.size(), 2u) << r.out;
  EXPECT_EQ(per_instance_lines, 4) << r.out;

  std::map<std::string, long> raw_short, raw_long;
  int raw_lines = 0;
  for (const auto& line : lines_of(read_file_bytes(raw))) {
    const json j = json::parse(line);
    ++raw_lines;
    EXPECT_EQ(j.at("status"), "solved") << line;
    EXPECT_EQ(j.at("agents"), 8);
    const long soc = j.at("result").at("soc").get<long>();
    (j.at("budget_ms") == 5 ? raw_short : raw_long)[j.at("binary").get<std::string>()] += soc;
  }
  EXPECT_EQ(raw_lines, 8);

  for (const std::string b : {"a", "b"}) {
    SCOPED_TRACE(b);
    const json& j = rows.at(b);
    EXPECT_EQ(j.at("family"), "random");
    EXPECT_EQ(j.at("instances"), 2);
    EXPECT_EQ(j.at("solved_both"), 2);  // 8 agents on a 17-21 map: solved well within 5 ms
    EXPECT_EQ(j.at("solved_short"), 2);
    EXPECT_EQ(j.at("short_ms"), 5);
    EXPECT_EQ(j.at("long_ms"), 20);
    const long s = j.at("soc_short").get<long>(), l = j.at("soc_long").get<long>();
    EXPECT_EQ(s, per_instance_short.at(b));
    EXPECT_EQ(l, per_instance_long.at(b));
    EXPECT_EQ(s, raw_short.at(b));
    EXPECT_EQ(l, raw_long.at(b));
    EXPECT_NEAR(j.at("excess_pct").get<double>(), 100.0 * s / l - 100, 1e-9);
    const auto& row = table.at(b);
    EXPECT_EQ(row[2], "2/2");
    EXPECT_EQ(number(row[3]), s);
    EXPECT_EQ(number(row[4]), l);
    EXPECT_EQ(row[6], std::to_string(j.at("within_2pct").get<int>()) + "/2");
  }
  EXPECT_DOUBLE_EQ(rows.at("a").at("short_vs_baseline").get<double>(), 1.0);
  EXPECT_NEAR(rows.at("b").at("short_vs_baseline").get<double>(),
              static_cast<double>(rows.at("b").at("soc_short").get<long>()) / rows.at("a").at("soc_short").get<long>(),
              1e-12);
}

TEST(BenchTraining, FailedAndUnsolvedRunsAreListedAndFailTheCommand) {
  TempDir dir;
  const std::string broken = fake_binary(dir, "broken", "not json", 0);
  const std::string unsolved = fake_binary(
      dir, "unsolved", R"({"solved":false,"soc":0,"makespan":0,"sum_of_loss":0,"soc_lb":9,"makespan_lb":3,"time_first_ms":-1,"time_total_ms":5,"iterations":1})",
      1);
  const auto r = run_mapfw_split("bench training --binary x=" + broken + " --binary y=" + unsolved +
                                 " --seeds 3 --agents 8 --budgets 5,20 --families mazes");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("failed: x mazes seed 3 at 5 ms: exit 0, no JSON result"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("failed: x mazes seed 3 at 20 ms"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not solved: y mazes seed 3 at 5 ms"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| y | mazes | 0/1 |"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("4 of 4 runs failed or found no plan"), std::string::npos) << r.err;
}

TEST(BenchTraining, ABinaryThatIsNotExecutableIsNamed) {
  TempDir dir;
  const std::string missing = dir.file("no-such-mapfw");
  const std::string plain = dir.write("not-executable", "#!/bin/sh\n");
  for (const auto& path : {missing, plain}) {
    const auto r = run_mapfw_split("bench training --binary old=" + path + " --seeds 0 --agents 8");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--binary"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
  }
}

TEST(BenchTraining, BadBudgetsFamiliesAndSeedsNameTheOption) {
  for (const std::string budgets : {"100", "100,abc", "0,100", "200,100", "5,10,20"}) {
    const auto r = run_mapfw_split("bench training --budgets " + budgets);
    EXPECT_EQ(r.code, 2) << budgets << ": " << r.err;
    EXPECT_NE(r.err.find("--budgets"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'" + budgets + "'"), std::string::npos) << r.err;
  }
  const auto family = run_mapfw_split("bench training --families random,forest");
  EXPECT_EQ(family.code, 2);
  EXPECT_NE(family.err.find("--families: unknown family 'forest'"), std::string::npos) << family.err;
  const auto seeds = run_mapfw_split("bench training --seeds 0,x");
  EXPECT_EQ(seeds.code, 2);
  EXPECT_NE(seeds.err.find("--seeds"), std::string::npos) << seeds.err;
}

}  // namespace
}  // namespace mapfw::test
