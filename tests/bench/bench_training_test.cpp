// mapfw-bench-training (bench/training) run for real on tiny budgets: its JSON lines, table, per-instance lines and
// --raw file agree with each other, also over several agent counts (aggregate rows = sums of the cells);
// --reuse of old --raw lines without an agent count; failed and unsolved runs are reported and fail the command;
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

CommandResult run_bench_training(const std::string& args) {
  return run_split(std::string(MAPFW_BINARY_DIR) + "/bench/training/mapfw-bench-training", args);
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
  const auto r = run_bench_training("--binary a=" + mapfw_binary() + " --binary b=" + mapfw_binary() +
                                 " --seeds 0-1 --agents 8 --budgets 5,20 --families random --per-instance --raw " + raw);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("[8/8]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ETA"), std::string::npos) << r.err;

  std::map<std::string, json> rows, all_rows;             // binary -> JSON cell row, JSON "all" row
  std::map<std::string, std::vector<std::string>> table;  // binary -> summary table cells
  std::map<std::string, long> per_instance_short, per_instance_long;
  int per_instance_lines = 0;
  for (const auto& line : lines_of(r.out)) {
    if (line.starts_with("{")) {
      const json j = json::parse(line);
      (j.at("row") == "cell" ? rows : all_rows)[j.at("binary").get<std::string>()] = j;
      EXPECT_NE(j.at("row"), "family") << "one agent count: no family rows beside the cells";
    } else if (line.starts_with("| a |") || line.starts_with("| b |")) {
      const auto c = cells(line);
      if (c.size() == 10 && c[1] == "random") table[c[0]] = c;
      if (c.size() == 7) {  // binary, family, agents, seed, SoC short, SoC long, excess
        ++per_instance_lines;
        EXPECT_EQ(c[2], "8");
        per_instance_short[c[0]] += std::stol(c[4]);
        per_instance_long[c[0]] += std::stol(c[5]);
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
    EXPECT_EQ(j.at("agents"), 8);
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
    EXPECT_EQ(row[2], "8");
    EXPECT_EQ(row[3], "2/2");
    EXPECT_EQ(number(row[4]), s);
    EXPECT_EQ(number(row[5]), l);
    EXPECT_EQ(row[7], std::to_string(j.at("within_2pct").get<int>()) + "/2");
    // One family, one agent count: the "all" row is the cell again.
    const json& all = all_rows.at(b);
    EXPECT_EQ(all.at("family"), "all");
    EXPECT_EQ(all.at("agents"), json::array({8}));
    EXPECT_EQ(all.at("soc_short"), s);
    EXPECT_EQ(all.at("soc_long"), l);
  }
  EXPECT_DOUBLE_EQ(rows.at("a").at("short_vs_baseline").get<double>(), 1.0);
  EXPECT_NEAR(rows.at("b").at("short_vs_baseline").get<double>(),
              static_cast<double>(rows.at("b").at("soc_short").get<long>()) / rows.at("a").at("soc_short").get<long>(),
              1e-12);
}

// Sums cell rows field by field and takes their worst instance, as an aggregate row must.
json sum_of_cells(const std::vector<json>& cells) {
  json sum = json::object();
  double worst = -1e9;
  for (const json& c : cells) {
    for (const char* field :
         {"instances", "solved_short", "solved_long", "solved_both", "soc_short", "soc_long", "within_2pct"})
      sum[field] = sum.value(field, 0L) + c.at(field).get<long>();
    if (c.at("worst_excess_pct").get<double>() > worst) {
      worst = c.at("worst_excess_pct").get<double>();
      sum["worst_excess_pct"] = worst;
      sum["worst"] = json::array({c.at("worst_family"), c.at("worst_agents"), c.at("worst_seed")});
    }
  }
  return sum;
}

TEST(BenchTraining, SeveralAgentCountsGiveCellFamilyAndAllRowsThatAreSumsOfTheCells) {
  // Every instance must be solved by both budgets here (the sums are over solved runs), so the short
  // budget is well above what LaCAM* needs on these small mazes even on a loaded machine: at 5 ms of
  // CPU, mazes seed 1 with 4 agents went unsolved once while other jobs shared the cores.
  TempDir dir;
  const std::string raw = dir.file("runs.jsonl");
  const auto r = run_bench_training("--seeds 0-1 --agents 4,8 --budgets 25,100 --families random,mazes "
                                 "--per-instance --raw " + raw);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("[16/16]"), std::string::npos) << r.err;

  std::vector<json> cell_rows, family_rows, all_rows;
  std::map<std::string, std::vector<std::string>> table;  // "family agents" -> table cells
  std::map<std::pair<std::string, int>, long> per_instance_short;
  for (const auto& line : lines_of(r.out)) {
    if (line.starts_with("{")) {
      const json j = json::parse(line);
      const std::string kind = j.at("row");
      (kind == "cell" ? cell_rows : kind == "family" ? family_rows : all_rows).push_back(j);
    } else if (line.starts_with("| this |")) {
      const auto c = cells(line);
      if (c.size() == 10) table[c[1] + " " + c[2]] = c;
      if (c.size() == 7) per_instance_short[{c[1], std::stoi(c[2])}] += std::stol(c[4]);
    }
  }
  ASSERT_EQ(cell_rows.size(), 4u) << r.out;
  ASSERT_EQ(family_rows.size(), 2u) << r.out;
  ASSERT_EQ(all_rows.size(), 1u) << r.out;
  EXPECT_EQ(table.size(), 7u) << r.out;  // the table has the same rows as the JSON lines

  auto check_row = [&](const json& row, const std::vector<json>& parts) {
    const json sum = sum_of_cells(parts);
    for (const auto& [field, value] : sum.items()) {
      if (field == "worst") continue;
      if (field == "worst_excess_pct") EXPECT_DOUBLE_EQ(row.at(field).get<double>(), value.get<double>()) << field;
      else EXPECT_EQ(row.at(field), value) << field << " of " << row.dump();
    }
    EXPECT_EQ(json::array({row.at("worst_family"), row.at("worst_agents"), row.at("worst_seed")}), sum.at("worst"));
    const long s = row.at("soc_short").get<long>(), l = row.at("soc_long").get<long>();
    EXPECT_NEAR(row.at("excess_pct").get<double>(), 100.0 * s / l - 100, 1e-9);
    const std::string agents = row.at("agents").is_array() ? "4,8" : std::to_string(row.at("agents").get<int>());
    const auto& t = table.at(row.at("family").get<std::string>() + " " + agents);
    EXPECT_EQ(t[3], std::to_string(row.at("solved_both").get<int>()) + "/" + std::to_string(row.at("instances").get<int>()));
    EXPECT_EQ(number(t[4]), s);
    EXPECT_EQ(number(t[5]), l);
    EXPECT_EQ(t[7], std::to_string(row.at("within_2pct").get<int>()) + "/" + std::to_string(row.at("instances").get<int>()));
  };
  for (const json& c : cell_rows) {
    SCOPED_TRACE(c.dump());
    EXPECT_EQ(c.at("instances"), 2);
    EXPECT_EQ(c.at("solved_both"), 2);
    EXPECT_EQ(c.at("soc_short"), per_instance_short.at({c.at("family"), c.at("agents")}));
    check_row(c, {c});
  }
  for (const json& f : family_rows) {
    SCOPED_TRACE(f.dump());
    EXPECT_EQ(f.at("agents"), json::array({4, 8}));
    std::vector<json> parts;
    for (const json& c : cell_rows)
      if (c.at("family") == f.at("family")) parts.push_back(c);
    ASSERT_EQ(parts.size(), 2u);
    check_row(f, parts);
  }
  EXPECT_EQ(all_rows[0].at("family"), "all");
  EXPECT_EQ(all_rows[0].at("instances"), 8);
  check_row(all_rows[0], cell_rows);

  // The --raw file carries every run's agent count; --reuse of it runs nothing and prints the same rows.
  int raw_lines = 0;
  for (const auto& line : lines_of(read_file_bytes(raw))) {
    ++raw_lines;
    const int n = json::parse(line).at("agents").get<int>();
    EXPECT_TRUE(n == 4 || n == 8) << line;
  }
  EXPECT_EQ(raw_lines, 16);
  const auto again = run_bench_training("--seeds 0-1 --agents 4,8 --budgets 25,100 --families random,mazes "
                                     "--reuse " + raw);
  ASSERT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_NE(again.err.find("bench training: 0 runs"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("16 reused"), std::string::npos) << again.err;
  for (const json& row : all_rows) EXPECT_NE(again.out.find(row.dump()), std::string::npos) << again.out;
}

TEST(BenchTraining, RawLinesWithoutAnAgentCountTakeTheSingleAgentsValueOrAreRefused) {
  TempDir dir;
  // A line as an older --raw file has it: no "agents" field.
  const std::string old_raw = dir.write(
      "old.jsonl",
      R"({"binary":"this","family":"random","seed":0,"budget_ms":20,"status":"solved","exit_code":0,"wall_ms":30,)"
      R"("result":{"solved":true,"soc":77,"makespan":9,"sum_of_loss":70,"soc_lb":60,"makespan_lb":8,"time_first_ms":1,"time_total_ms":20,"iterations":3}})"
      "\n");
  const auto single = run_bench_training("--seeds 0 --agents 4 --budgets 5,20 --families random --per-instance "
                                      "--reuse " + old_raw);
  ASSERT_EQ(single.code, 0) << single.out << single.err;
  EXPECT_NE(single.err.find("1 runs (1 binaries"), std::string::npos) << single.err;  // only the 5 ms run is new
  EXPECT_NE(single.out.find("| this | random | 4 | 0 | "), std::string::npos) << single.out;
  EXPECT_NE(single.out.find(" | 77 | "), std::string::npos) << single.out;  // the reused 20 ms SoC

  const auto several = run_bench_training("--seeds 0 --agents 4,8 --budgets 5,20 --families random --reuse " +
                                       old_raw);
  EXPECT_EQ(several.code, 2) << several.out << several.err;
  EXPECT_NE(several.err.find(old_raw + ":1"), std::string::npos) << several.err;
  EXPECT_NE(several.err.find("no \"agents\" field"), std::string::npos) << several.err;
  EXPECT_EQ(several.out, "");
}

TEST(BenchTraining, FailedAndUnsolvedRunsAreListedAndFailTheCommand) {
  TempDir dir;
  const std::string broken = fake_binary(dir, "broken", "not json", 0);
  const std::string unsolved = fake_binary(
      dir, "unsolved", R"({"solved":false,"soc":0,"makespan":0,"sum_of_loss":0,"soc_lb":9,"makespan_lb":3,"time_first_ms":-1,"time_total_ms":5,"iterations":1})",
      1);
  const auto r = run_bench_training("--binary x=" + broken + " --binary y=" + unsolved +
                                 " --seeds 3 --agents 8 --budgets 5,20 --families mazes");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("failed: x mazes 8 agents seed 3 at 5 ms: exit 0, no JSON result"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("failed: x mazes 8 agents seed 3 at 20 ms"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not solved: y mazes 8 agents seed 3 at 5 ms"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| y | mazes | 8 | 0/1 |"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("4 of 4 runs failed or found no plan"), std::string::npos) << r.err;
}

TEST(BenchTraining, ABinaryThatIsNotExecutableIsNamed) {
  TempDir dir;
  const std::string missing = dir.file("no-such-mapfw");
  const std::string plain = dir.write("not-executable", "#!/bin/sh\n");
  for (const auto& path : {missing, plain}) {
    const auto r = run_bench_training("--binary old=" + path + " --seeds 0 --agents 8");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--binary"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
  }
}

TEST(BenchTraining, BadBudgetsFamiliesAndSeedsNameTheOption) {
  for (const std::string budgets : {"100", "100,abc", "0,100", "200,100", "5,10,20"}) {
    const auto r = run_bench_training("--budgets " + budgets);
    EXPECT_EQ(r.code, 2) << budgets << ": " << r.err;
    EXPECT_NE(r.err.find("--budgets"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'" + budgets + "'"), std::string::npos) << r.err;
  }
  const auto family = run_bench_training("--families random,forest");
  EXPECT_EQ(family.code, 2);
  EXPECT_NE(family.err.find("--families: unknown family 'forest'"), std::string::npos) << family.err;
  const auto seeds = run_bench_training("--seeds 0,x");
  EXPECT_EQ(seeds.code, 2);
  EXPECT_NE(seeds.err.find("--seeds"), std::string::npos) << seeds.err;
  for (const std::string agents : {"16,x", "0,16", "16,16"}) {
    const auto r = run_bench_training("--agents " + agents);
    EXPECT_EQ(r.code, 2) << agents << ": " << r.err;
    EXPECT_NE(r.err.find("--agents"), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace mapfw::test
