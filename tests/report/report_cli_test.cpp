// `mapfw report --compare`: the paired comparison of two solvers on the episodes both ran,
// from a real `mapfw eval --out` file, printed and written to paired.csv.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "cli_runner.hpp"

namespace {

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(ReportCli, ComparesTwoSolversEpisodeByEpisode) {
  const auto dir = mapfw::test::fresh_temp_dir("report-compare");
  const std::string results = (dir / "r.jsonl").string(), out = (dir / "rep").string();
  const auto eval = mapfw::test::run_mapfw("eval --family random --count 6 --agents 8,16 --solver greedy,pibt --threads 1 --out " +
                                           results);
  ASSERT_EQ(eval.code, 0) << eval.out;
  const auto r = mapfw::test::run_mapfw("report --results " + results + " --out " + out + " --compare pibt greedy");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("paired: A = pibt, B = greedy"), std::string::npos) << r.out;
  // ISR and runtime are plotted too; the run's metadata heads the page; CSR has its Wilson interval.
  const std::string html = mapfw::test::read_file_bytes(out + "/index.html");
  for (const char* metric : {"csr", "isr", "soc", "makespan", "wall_ms"})
    EXPECT_NE(html.find("data-metric=\"" + std::string(metric) + "\""), std::string::npos) << metric;
  for (const char* key : {"report by", "made", "machine", "suites", "horizons", "models (SHA-256)"})
    EXPECT_NE(html.find("<tr data-key=\"" + std::string(key) + "\">"), std::string::npos) << key;
  EXPECT_NE(html.find("Wilson score intervals"), std::string::npos);
  const auto csv = lines_of(out + "/paired.csv");
  ASSERT_EQ(csv.size(), 3u);  // the header, then 8 and 16 agents
  EXPECT_EQ(csv[0].rfind("a,b,family,agents,pairs,unpaired,isr_a,isr_b,isr_diff,", 0), 0u);
  for (int i = 1; i <= 2; ++i) {
    std::stringstream fields(csv[i]);
    std::vector<std::string> f;
    for (std::string v; std::getline(fields, v, ',');) f.push_back(v);
    ASSERT_EQ(f.size(), 17u) << csv[i];
    EXPECT_EQ(f[0], "pibt");
    EXPECT_EQ(f[1], "greedy");
    EXPECT_EQ(f[2], "random");
    EXPECT_EQ(f[3], i == 1 ? "8" : "16");
    EXPECT_EQ(f[4], "6") << "six maps, each run by both solvers";
    EXPECT_EQ(f[5], "0");
    // The difference of the means equals the mean of the differences, and the win counts add up.
    EXPECT_NEAR(std::stod(f[6]) - std::stod(f[7]), std::stod(f[8]), 1e-5);
    EXPECT_EQ(std::stoi(f[14]) + std::stoi(f[15]) + std::stoi(f[16]), 6);
    EXPECT_GE(std::stod(f[8]), 0.0) << "PIBT reaches at least greedy's ISR on these maps";
  }
}

TEST(ReportCli, CompareRefusesALabelThatNamesNothingAndAnOddCount) {
  const auto dir = mapfw::test::fresh_temp_dir("report-compare-bad");
  const std::string results = (dir / "r.jsonl").string();
  ASSERT_EQ(mapfw::test::run_mapfw("eval --family random --count 2 --agents 8 --solver greedy --threads 1 --out " + results).code, 0);
  const auto unknown = mapfw::test::run_mapfw("report --results " + results + " --out " + (dir / "a").string() +
                                              " --compare pibt greedy");
  EXPECT_EQ(unknown.code, 2) << unknown.out;
  EXPECT_NE(unknown.out.find("no episode of 'pibt' in the results (labels: 'greedy')"), std::string::npos) << unknown.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "a" / "index.html")) << "nothing is written when a comparison fails";
  const auto odd = mapfw::test::run_mapfw("report --results " + results + " --out " + (dir / "b").string() + " --compare greedy");
  EXPECT_EQ(odd.code, 2) << odd.out;
  EXPECT_NE(odd.out.find("--compare takes two labels"), std::string::npos) << odd.out;
}

}  // namespace
