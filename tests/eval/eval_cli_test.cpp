// `mapfw eval --suite ... --out ...` as a user runs it: a real process, real files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "temp_dir.hpp"

namespace {

const std::string kMapfw = std::string(MAPFW_BINARY_DIR) + "/app/mapfw";
const std::string kShared = MAPFW_SHARED_DIR;

struct CliResult {
  int rc = -1;
  std::string output;
};

CliResult mapfw(const mapfw::test::TempDir& dir, const std::string& args) {
  const std::string log = dir.file("out.log");
  const int rc = std::system((kMapfw + " " + args + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>())};
}

std::vector<nlohmann::json> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

TEST(EvalCli, UnknownSuitesAndMissingMapsFailWithTheOptionToGive) {
  mapfw::test::TempDir dir;
  const CliResult unknown = mapfw(dir, "eval --suite no-such-suite --solver greedy");
  EXPECT_EQ(unknown.rc, 2);
  EXPECT_NE(unknown.output.find("neither a suite file nor a built-in suite"), std::string::npos) << unknown.output;
  const CliResult missing = mapfw(dir, "eval --suite movingai-quick --solver greedy");
  EXPECT_EQ(missing.rc, 2);
  EXPECT_NE(missing.output.find("--maps-dir"), std::string::npos) << missing.output;
  const CliResult bad_solver = mapfw(dir, "eval --suite puzzles-quick --solver no-such-solver");
  EXPECT_EQ(bad_solver.rc, 2);
  EXPECT_NE(bad_solver.output.find("unknown solver 'no-such-solver'"), std::string::npos) << bad_solver.output;
}

TEST(EvalCli, BuiltinSuiteWithMapsDirWritesOneLinePerEpisode) {
  mapfw::test::TempDir dir;
  const CliResult run = mapfw(dir, "eval --suite movingai-quick --maps-dir " + kShared +
                                 "/data/maps/movingai_street --solver greedy --agents 8 --threads 2 --out " + dir.file("r.jsonl"));
  ASSERT_EQ(run.rc, 0) << run.output;
  const auto lines = lines_of(dir.file("r.jsonl"));
  ASSERT_EQ(lines.size(), 4u);  // 4 picked tiles x 1 agent count x 1 seed
  for (const auto& j : lines) {
    EXPECT_EQ(j.at("suite"), "movingai-quick");
    EXPECT_EQ(j.at("family"), "movingai");
    EXPECT_EQ(j.at("agents"), 8);
    EXPECT_EQ(j.at("max_steps"), 256);
  }
  EXPECT_NE(run.output.find("4 episode(s)"), std::string::npos) << run.output;
}

TEST(EvalCli, PublishedConfigRunsWithTheMapsGivenBeside) {
  mapfw::test::TempDir dir;
  const CliResult run = mapfw(dir, "eval --suite " + kShared + "/data/configs/mapf-world-suites/05-puzzles.yaml --maps " + kShared +
                                 "/data/maps/puzzles/maps.yaml --solver greedy --seeds 0 --out " + dir.file("p.jsonl"));
  ASSERT_EQ(run.rc, 0) << run.output;
  const auto lines = lines_of(dir.file("p.jsonl"));
  EXPECT_EQ(lines.size(), 48u);  // 16 puzzles x agents 2,3,4 x seed 0
  EXPECT_EQ(lines.front().at("family"), "puzzles");
  EXPECT_NE(run.output.find("puzzles: 16 map(s) x 1 seed(s), horizon 128"), std::string::npos) << run.output;
}

// A bad command line exits 2 (docs/service.md), whatever CLI11's own code for
// the error; asking for help or the version is not an error.
TEST(EvalCli, UsageErrorsExitTwoAndHelpExitsZero) {
  mapfw::test::TempDir dir;
  const CliResult bogus = mapfw(dir, "eval --bogus");
  EXPECT_EQ(bogus.rc, 2) << bogus.output;
  EXPECT_NE(bogus.output.find("--bogus"), std::string::npos) << bogus.output;
  const CliResult bad_value = mapfw(dir, "eval --max-steps many");  // CLI11's ConversionError
  EXPECT_EQ(bad_value.rc, 2) << bad_value.output;
  const CliResult no_command = mapfw(dir, "");  // CLI11's RequiredError
  EXPECT_EQ(no_command.rc, 2) << no_command.output;
  const CliResult help = mapfw(dir, "eval --help");
  EXPECT_EQ(help.rc, 0) << help.output;
  EXPECT_NE(help.output.find("--suite"), std::string::npos) << help.output;
  EXPECT_EQ(mapfw(dir, "--version").rc, 0);
}

}  // namespace
