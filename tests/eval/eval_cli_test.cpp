// `mapfw eval --suite ... --out ...` as a user runs it: a real process, real files.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "json_lines.hpp"

namespace {

const std::string kShared = MAPFW_SHARED_DIR;

using mapfw::test::CommandResult;
using mapfw::test::json_lines_of;
using mapfw::test::run_mapfw;

TEST(EvalCli, UnknownSuitesAndMissingMapsFailWithTheOptionToGive) {
  mapfw::test::TempDir dir;
  const CommandResult unknown = run_mapfw("eval --suite no-such-suite --solver greedy");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.out.find("neither a suite file nor a built-in suite"), std::string::npos) << unknown.out;
  const CommandResult missing = run_mapfw("eval --suite movingai-quick --solver greedy");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("--maps-dir"), std::string::npos) << missing.out;
  const CommandResult bad_solver = run_mapfw("eval --suite puzzles-quick --solver no-such-solver");
  EXPECT_EQ(bad_solver.code, 2);
  EXPECT_NE(bad_solver.out.find("unknown solver 'no-such-solver'"), std::string::npos) << bad_solver.out;
}

TEST(EvalCli, BuiltinSuiteWithMapsDirWritesOneLinePerEpisode) {
  mapfw::test::TempDir dir;
  const CommandResult run = run_mapfw("eval --suite movingai-quick --maps-dir " + kShared +
                                 "/data/maps/movingai_street --solver greedy --agents 8 --threads 2 --out " + dir.file("r.jsonl"));
  ASSERT_EQ(run.code, 0) << run.out;
  const auto lines = json_lines_of(dir.file("r.jsonl"));
  ASSERT_EQ(lines.size(), 4u);  // 4 picked tiles x 1 agent count x 1 seed
  for (const auto& j : lines) {
    EXPECT_EQ(j.at("suite"), "movingai-quick");
    EXPECT_EQ(j.at("family"), "movingai");
    EXPECT_EQ(j.at("agents"), 8);
    EXPECT_EQ(j.at("max_steps"), 256);
  }
  EXPECT_NE(run.out.find("4 episode(s)"), std::string::npos) << run.out;
}

TEST(EvalCli, PublishedConfigRunsWithTheMapsGivenBeside) {
  mapfw::test::TempDir dir;
  const CommandResult run = run_mapfw("eval --suite " + kShared + "/data/configs/mapf-world-suites/05-puzzles.yaml --maps " + kShared +
                                 "/data/maps/puzzles/maps.yaml --solver greedy --seeds 0 --out " + dir.file("p.jsonl"));
  ASSERT_EQ(run.code, 0) << run.out;
  const auto lines = json_lines_of(dir.file("p.jsonl"));
  EXPECT_EQ(lines.size(), 48u);  // 16 puzzles x agents 2,3,4 x seed 0
  EXPECT_EQ(lines.front().at("family"), "puzzles");
  EXPECT_NE(run.out.find("puzzles: 16 map(s) x 1 seed(s), horizon 128"), std::string::npos) << run.out;
}

// A bad command line exits 2 (docs/service.md), whatever CLI11's own code for
// the error; asking for help or the version is not an error.
TEST(EvalCli, UsageErrorsExitTwoAndHelpExitsZero) {
  mapfw::test::TempDir dir;
  const CommandResult bogus = run_mapfw("eval --bogus");
  EXPECT_EQ(bogus.code, 2) << bogus.out;
  EXPECT_NE(bogus.out.find("--bogus"), std::string::npos) << bogus.out;
  const CommandResult bad_value = run_mapfw("eval --max-steps many");  // CLI11's ConversionError
  EXPECT_EQ(bad_value.code, 2) << bad_value.out;
  const CommandResult no_command = run_mapfw("");  // CLI11's RequiredError
  EXPECT_EQ(no_command.code, 2) << no_command.out;
  const CommandResult help = run_mapfw("eval --help");
  EXPECT_EQ(help.code, 0) << help.out;
  EXPECT_NE(help.out.find("--suite"), std::string::npos) << help.out;
  EXPECT_EQ(run_mapfw("--version").code, 0);
}

// A weight file that is not there is named as missing, not as a file of the wrong kind.
TEST(EvalCli, MissingModelFileIsNamedAsMissing) {
  mapfw::test::TempDir dir;
  const CommandResult r =
      run_mapfw("eval --family random --count 1 --agents 2 --solver mapfw-fast --model " + dir.file("absent.mfw"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("absent.mfw: cannot open the weight file"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("bad magic"), std::string::npos) << r.out;
}

// A model's episodes run in batches of 64 and more, and progress used to come only when a batch
// ended: this run (four episodes, one batch) printed one line, at its end. Now a line comes at
// every tenth of the episodes' steps while the batch runs, with an ETA (stderr is a pipe here,
// so the lines are a log's, not a redrawn terminal line). Counted, not timed.
TEST(EvalCli, InProcessModelEvalReportsProgressInsideABatch) {
  const std::string model = std::string(MAPFW_SOURCE_DIR) + "/models/tiny/model.mfw";
  const CommandResult r = mapfw::test::run_mapfw_split(
      "eval --family random --count 2 --agents 16 --seeds 0-1 --max-steps 64 --solver mapfw-fast --threads 1 --model " + model);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::regex line(R"(^random mapfw-fast (\d+)/4 \((\d+)%\)(.*)$)");
  int inside = 0, with_eta = 0, at_end = 0;
  std::istringstream err(r.err);
  for (std::string text; std::getline(err, text);) {
    std::smatch m;
    if (!std::regex_match(text, m, line)) continue;
    const int done = std::stoi(m[1]), percent = std::stoi(m[2]);
    if (done == 4) ++at_end;
    if (done < 4 && percent > 0) ++inside;
    if (done < 4 && m[3].str().find("ETA") != std::string::npos) ++with_eta;
  }
  EXPECT_GE(inside, 3) << r.err;
  EXPECT_GE(with_eta, 3) << r.err;
  EXPECT_EQ(at_end, 1) << r.err;
}

// An option that cannot apply used to be ignored (`--suite X --count 16` ran the suite's own maps),
// and a meaningless value ran (`--agents 0` reported CSR 1.000): both are usage errors now.
TEST(EvalCli, OptionsThatCannotApplyAndMeaninglessValuesAreErrors) {
  const CommandResult count = run_mapfw("eval --suite puzzles-quick --solver greedy --count 16");
  EXPECT_EQ(count.code, 2) << count.out;
  EXPECT_NE(count.out.find("--suite excludes --count"), std::string::npos) << count.out;
  const CommandResult maps_dir = run_mapfw("eval --family random --count 1 --agents 2 --maps-dir /tmp");
  EXPECT_EQ(maps_dir.code, 2) << maps_dir.out;
  EXPECT_NE(maps_dir.out.find("--maps-dir requires --suite"), std::string::npos) << maps_dir.out;
  const CommandResult zero = run_mapfw("eval --family random --count 1 --agents 0 --solver greedy");
  EXPECT_EQ(zero.code, 2) << zero.out;
  EXPECT_NE(zero.out.find("--agents: '0' lies outside 1..100000"), std::string::npos) << zero.out;
  const CommandResult negative_seed = run_mapfw("eval --family random --count 1 --agents 2 --seeds -1 --solver greedy");
  EXPECT_EQ(negative_seed.code, 2) << negative_seed.out;
  const CommandResult no_maps = run_mapfw("eval --family random --count 0 --agents 2 --solver greedy");
  EXPECT_EQ(no_maps.code, 2) << no_maps.out;
}

}  // namespace
