// `mapfw eval --out FILE` keeps results: it is appended as episodes end, an existing file is
// refused unless --resume or --force, --resume runs only what is missing (and only for the same
// run), and a real SIGINT stops the run with every finished episode kept. Real processes, real files.
#include <gtest/gtest.h>

#include <signal.h>

#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "json_lines.hpp"
#include "process.hpp"

namespace {

using mapfw::test::CommandResult;
using mapfw::test::json_lines_of;
using mapfw::test::run_mapfw;

// The episodes of a file by what identifies them (not their metrics or time).
std::multiset<std::string> identities(const std::vector<nlohmann::json>& lines) {
  std::multiset<std::string> out;
  for (const auto& j : lines)
    out.insert(j.at("family").get<std::string>() + " " + j.at("solver").get<std::string>() + " " +
               j.at("map_hash").get<std::string>() + " " + std::to_string(j.at("agents").get<int>()) + " " +
               std::to_string(j.at("seed").get<uint64_t>()));
  return out;
}

const std::string kEval = "eval --family random --count 2 --seeds 0-1 --solver greedy --threads 1 --out ";

TEST(EvalOut, AnExistingFileIsRefusedUnlessResumeOrForce) {
  mapfw::test::TempDir dir;
  const std::string out = dir.file("r.jsonl");
  const CommandResult first = run_mapfw(kEval + out + " --agents 4");
  ASSERT_EQ(first.code, 0) << first.out;
  const auto before = json_lines_of(out);
  ASSERT_EQ(before.size(), 4u);

  const CommandResult again = run_mapfw(kEval + out + " --agents 4");
  EXPECT_EQ(again.code, 2) << again.out;
  EXPECT_NE(again.out.find("already holds results; --resume"), std::string::npos) << again.out;
  EXPECT_EQ(json_lines_of(out), before);  // untouched

  // --resume with one more agent count runs only the new episodes and appends them.
  const CommandResult more = run_mapfw(kEval + out + " --agents 4,8 --resume");
  ASSERT_EQ(more.code, 0) << more.out;
  EXPECT_NE(more.out.find("resume: 4 episode(s) already in"), std::string::npos) << more.out;
  EXPECT_NE(more.out.find("\n4 episode(s) in"), std::string::npos) << more.out;  // only the new ones ran
  const auto after = json_lines_of(out);
  ASSERT_EQ(after.size(), 8u);
  EXPECT_EQ(std::vector<nlohmann::json>(after.begin(), after.begin() + 4), before);
  // The table covers the file's episodes too: 4 at 4 agents, 4 at 8.
  EXPECT_NE(more.out.find("greedy       4         4"), std::string::npos) << more.out;
  EXPECT_NE(more.out.find("greedy       8         4"), std::string::npos) << more.out;

  // A resume with other options is refused, naming what differs; the file stays as it was.
  const CommandResult other = run_mapfw(kEval + out + " --agents 4,8 --max-steps 64 --resume");
  EXPECT_EQ(other.code, 2) << other.out;
  EXPECT_NE(other.out.find("horizon 128 not in this run"), std::string::npos) << other.out;
  EXPECT_EQ(json_lines_of(out).size(), 8u);

  const CommandResult forced = run_mapfw(kEval + out + " --agents 4 --force");
  ASSERT_EQ(forced.code, 0) << forced.out;
  EXPECT_EQ(json_lines_of(out).size(), 4u);
  EXPECT_EQ(run_mapfw(kEval + out + " --agents 4 --force --resume").code, 2);  // one or the other
}

// A torn last line (a run killed while writing) is dropped on --resume and its episode rerun.
TEST(EvalOut, ResumeDropsATornLastLine) {
  mapfw::test::TempDir dir;
  const std::string out = dir.file("r.jsonl");
  ASSERT_EQ(run_mapfw(kEval + out + " --agents 4").code, 0);
  std::string text = mapfw::test::read_file_bytes(out);
  text.resize(text.size() - 20);  // the last line loses its end and its newline
  std::ofstream(out, std::ios::binary | std::ios::trunc) << text;
  const CommandResult resumed = run_mapfw(kEval + out + " --agents 4 --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("its last line was cut off"), std::string::npos) << resumed.out;
  EXPECT_NE(resumed.out.find("\n1 episode(s) in"), std::string::npos) << resumed.out;
  const auto lines = json_lines_of(out);
  EXPECT_EQ(lines.size(), 4u);
  const auto ids = identities(lines);
  EXPECT_EQ(std::set<std::string>(ids.begin(), ids.end()).size(), 4u);
}

// Ctrl-C (a real SIGINT) after some episodes: exit 130, every finished episode in the file as a
// whole line, a message naming --resume; the resume then completes exactly the missing ones.
TEST(EvalOut, SigintKeepsEveryFinishedEpisodeAndResumeCompletesTheRun) {
  mapfw::test::TempDir dir;
  const std::string out = dir.file("r.jsonl");
  const std::string args = "--family random --count 2 --agents 16 --seeds 0-799 --solver pibt --threads 1 --out " + out;
  std::vector<std::string> argv{mapfw::test::mapfw_binary()};
  std::istringstream words("eval " + args);
  for (std::string w; words >> w;) argv.push_back(w);
  mapfw::test::Process eval(argv, dir.file("eval.log"));
  // Some episodes are in the file while the run goes on.
  ASSERT_TRUE(mapfw::test::eventually([&] { return mapfw::test::read_file_bytes(out).size() > 0; }, mapfw::test::kHangGuard))
      << eval.output();
  eval.signal(SIGINT);
  EXPECT_EQ(eval.wait(), 130) << eval.output();
  EXPECT_NE(eval.output().find("run the same command with --resume"), std::string::npos) << eval.output();
  const auto kept = json_lines_of(out);  // each line parses: whole lines only
  ASSERT_GT(kept.size(), 0u);
  ASSERT_LT(kept.size(), 1600u) << "the run ended before the signal; make it longer";
  EXPECT_NE(eval.output().find(std::to_string(kept.size()) + " episode(s) of this run are in"), std::string::npos)
      << eval.output();

  const CommandResult resumed = run_mapfw("eval " + args + " --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.out;
  const auto all = json_lines_of(out);
  EXPECT_EQ(all.size(), 1600u);
  const auto ids = identities(all);
  EXPECT_EQ(std::set<std::string>(ids.begin(), ids.end()).size(), 1600u);  // each episode once
}

}  // namespace
