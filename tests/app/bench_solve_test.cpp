// `mapfw bench solve` run for real on a two-line list with tiny budgets: the JSON lines parse and say what
// the list asked for, the table has one row per line that matches it; a malformed list line is refused
// before anything runs, naming the list file, the line and the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace mapfw::test {
namespace {

using nlohmann::json;

const std::string kMovingAI = std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai/";

std::vector<std::string> words_of(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

// One generated map in DIR/maps, written by `mapfw gen-maps`; its path relative to DIR.
std::string generated_map(const TempDir& dir) {
  const auto r = run_mapfw("gen-maps --family random --count 1 --seed 4 --out " + dir.file("maps"));
  EXPECT_EQ(r.code, 0) << r.out;
  for (const auto& e : std::filesystem::directory_iterator(dir.file("maps")))
    if (e.path().extension() == ".map") return "maps/" + e.path().filename().string();
  ADD_FAILURE() << "gen-maps wrote no .map file";
  return "";
}

TEST(BenchSolve, TwoLineListGivesAJsonLineAndATableRowPerLine) {
  TempDir dir;
  const std::string map = generated_map(dir);
  // Line 2: a relative map (read from the list's folder), instance sampled by seed 3; line 4: a shipped
  // map and scenario, PIBT on two threads, the default seed.
  const std::string list = dir.write("list.txt", "# two rows\n" + map + " - 6 20 1 lacam 3\n\n" + kMovingAI +
                                                     "random-32-32-10.map " + kMovingAI +
                                                     "random-32-32-10-random-1.scen 10 30 2 pibt  # comment\n");
  const auto r = run_mapfw_split("bench solve --list " + list);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("[2/2] pibt"), std::string::npos) << r.err;

  std::vector<json> rows;
  std::vector<std::vector<std::string>> table;
  bool in_table = false;
  for (std::istringstream in(r.out); !in.eof();) {
    std::string line;
    std::getline(in, line);
    if (line.starts_with("{")) rows.push_back(json::parse(line));
    else if (line.starts_with("map ")) in_table = true;  // the table's header
    else if (in_table && !line.empty()) table.push_back(words_of(line));
  }
  ASSERT_EQ(rows.size(), 2u) << r.out;
  ASSERT_EQ(table.size(), 2u) << r.out;

  const std::vector<std::string> maps = {dir.file(map), kMovingAI + "random-32-32-10.map"};
  const std::vector<std::string> scens = {"-", kMovingAI + "random-32-32-10-random-1.scen"};
  const std::vector<std::string> stems = {std::filesystem::path(map).stem().string(), "random-32-32-10"};
  const std::vector<int> agents = {6, 10}, threads = {1, 2}, limits = {20, 30}, seeds = {3, 0};
  const std::vector<std::string> solvers = {"lacam", "pibt"};
  for (size_t k = 0; k < 2; ++k) {
    SCOPED_TRACE(rows[k].dump());
    const json& j = rows[k];
    EXPECT_EQ(j.at("map"), maps[k]);
    EXPECT_EQ(j.at("scen"), scens[k]);
    EXPECT_EQ(j.at("agents"), agents[k]);
    EXPECT_EQ(j.at("solver"), solvers[k]);
    EXPECT_EQ(j.at("threads"), threads[k]);
    EXPECT_EQ(j.at("time_limit_ms"), limits[k]);
    EXPECT_EQ(j.at("seed"), seeds[k]);
    EXPECT_EQ(j.at("clock"), "wall");
    ASSERT_EQ(j.at("solved"), true);  // a few agents on a sparse map
    const long soc = j.at("soc").get<long>(), lb = j.at("soc_lb").get<long>();
    EXPECT_GE(soc, lb);
    EXPECT_GT(lb, 0);
    // map N thr limit_ms t_first_ms soc soc_lb soc/lb makespan wall_ms
    const auto& t = table[k];
    ASSERT_EQ(t.size(), 10u);
    EXPECT_EQ(t[0], stems[k]);
    EXPECT_EQ(std::stoi(t[1]), agents[k]);
    EXPECT_EQ(std::stoi(t[2]), threads[k]);
    EXPECT_EQ(std::stoi(t[3]), limits[k]);
    EXPECT_EQ(std::stol(t[5]), soc);
    EXPECT_EQ(std::stol(t[6]), lb);
    EXPECT_NEAR(std::stod(t[7]), static_cast<double>(soc) / lb, 1e-3);
    EXPECT_EQ(std::stoi(t[8]), j.at("makespan").get<int>());
  }
}

TEST(BenchSolve, AMalformedListLineIsRefusedNamingFileLineAndField) {
  TempDir dir;
  const std::string map = kMovingAI + "random-32-32-10.map", scen = kMovingAI + "random-32-32-10-random-1.scen";
  struct Case {
    std::string line, expected;
  };
  const std::vector<Case> cases = {
      {map + " - 10 20", "expected MAP SCEN AGENTS TIME_LIMIT_MS THREADS [SOLVER] [SEED], got 4 field(s)"},
      {map + " - 10 20 1 lacam 0 extra", "expected MAP SCEN AGENTS TIME_LIMIT_MS THREADS [SOLVER] [SEED], got 8 field(s)"},
      {map + " - ten 20 1", "AGENTS: expected a positive integer, got 'ten'"},
      {map + " - 0 20 1", "AGENTS: expected a positive integer, got '0'"},
      {map + " - 10 20x 1", "TIME_LIMIT_MS: expected a positive number, got '20x'"},
      {map + " - 10 20 1.5", "THREADS: expected a positive integer, got '1.5'"},
      {map + " - 10 20 1 astar", "SOLVER: expected lacam or pibt, got 'astar'"},
      {map + " - 10 20 1 lacam -3", "SEED: expected a non-negative integer, got '-3'"},
      {dir.file("no-such.map") + " - 10 20 1", "MAP: no such file '" + dir.file("no-such.map") + "'"},
      {map + " no-such.scen 10 20 1", "SCEN: no such file '" + dir.file("no-such.scen") + "'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.line);
    // Line 2 is good and would run first: nothing runs when a later line is bad.
    const std::string list = dir.write("list.txt", "# rows\n" + map + " - 4 20 1\n" + c.line + "\n");
    const auto r = run_mapfw_split("bench solve --list " + list);
    EXPECT_EQ(r.code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find(list + ":3: " + c.expected), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
  }
  // A well-formed line whose scenario holds fewer agents than asked fails when its row is loaded: the error
  // names the list line as well as the scenario.
  const std::string list = dir.write("list.txt", map + " " + scen + " 100000 20 1\n");
  const auto r = run_mapfw_split("bench solve --list " + list);
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find(list + ":1: " + scen), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

}  // namespace
}  // namespace mapfw::test
