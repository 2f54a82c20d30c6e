// `mapfw model init|info` and `mapfw eval` with MAPF-World solvers, run as a user would.
#include <gtest/gtest.h>

#include "cli_runner.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

#include "mapfw/model/weights.hpp"

namespace mapfw {
namespace {

namespace fs = std::filesystem;

using test::CommandResult;
CommandResult run(const std::string& args) { return test::run_mapfw(args); }
fs::path temp_dir(const std::string& name) { return test::fresh_temp_dir("mapfw-model-cli-" + name); }

}  // namespace

TEST(ModelCli, InitInfoAndEvalWithEveryMode) {
  const fs::path d = temp_dir("eval");
  const std::string file = (d / "tiny.mapfw").string();
  CommandResult r = run("model init --config tiny --seed 3 -o " + file);
  ASSERT_EQ(r.code, 0) << r.out;
  // The model's name is the SHA-256 of its content; the file's SHA-256 (as sha256sum
  // prints it) is shown as its provenance, and the FNV-1a checksum inside the file
  // by `info` only, as a checksum.
  const CommandResult sum = test::run_shell("sha256sum " + file);
  ASSERT_EQ(sum.code, 0) << sum.out;
  const std::string hash = sum.out.substr(0, 64);
  const std::string checksum = mapfw::model::read_weights(file).checksum();
  const std::string name = mapfw::model::content_sha256(mapfw::model::read_weights(file));
  EXPECT_NE(r.out.find("model " + name + " (file sha256 " + hash + ")"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(checksum), std::string::npos) << r.out;
  r = run("model info " + file);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("178115"), std::string::npos) << r.out;  // tiny's parameter count
  EXPECT_NE(r.out.find("model       " + name), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("file sha256 " + hash), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("checksum    " + checksum), std::string::npos) << r.out;

  r = run("eval --family random --count 2 --seed 0 --agents 4 --max-steps 12 --threads 1 --model " + file +
          " --solver mapfw-fast,slow:2,thinking:2+sample --json");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* name : {"mapfw-fast", "mapfw-slow2", "mapfw-think2+sample"})
    EXPECT_NE(r.out.find(name), std::string::npos) << name << "\n" << r.out;
  EXPECT_NE(r.out.find("\"model_hash\":\"" + name + "\""), std::string::npos)
      << "the model's content SHA-256 is recorded with the episodes\n" << r.out;
  EXPECT_EQ(r.out.find(hash), std::string::npos) << "the file's SHA-256 names no episode\n" << r.out;
  EXPECT_EQ(r.out.find(checksum), std::string::npos) << "the checksum names no episode\n" << r.out;
}

TEST(ModelCli, ShieldedSolverIsRegisteredUnderItsOwnName) {
  const fs::path d = temp_dir("shield");
  const std::string file = (d / "tiny.mapfw").string();
  ASSERT_EQ(run("model init --config tiny --seed 4 -o " + file).code, 0);
  CommandResult r = run("eval --list-solvers");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("mapfw-fast+shield\t"), std::string::npos) << r.out;
  r = run("eval --family random --count 2 --seed 1 --agents 16 --max-steps 16 --threads 1 --model " + file +
          " --solver mapfw-fast+shield,slow:2+shield --json");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* name : {"\"mapfw-fast+shield\"", "\"mapfw-slow2+shield\""})
    EXPECT_NE(r.out.find(name), std::string::npos) << name << "\n" << r.out;
}

TEST(ModelCli, BadWeightFilesAndMissingModelFailClearly) {
  const fs::path d = temp_dir("bad");
  const std::string file = (d / "tiny.mapfw").string();
  ASSERT_EQ(run("model init --config tiny -o " + file).code, 0);
  EXPECT_NE(run("model init --config huge -o " + file).code, 0);
  CommandResult r = run("eval --family random --count 1 --agents 2 --max-steps 4 --solver mapfw-fast");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("--model"), std::string::npos) << r.out;
  // Flip one byte in the middle of the data: the checksum catches it.
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(file) / 2));
    f.put('\x7f');
  }
  r = run("eval --family random --count 1 --agents 2 --max-steps 4 --solver mapfw-fast --model " + file);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("checksum mismatch"), std::string::npos) << r.out;
  r = run("model info " + file);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find(file), std::string::npos) << r.out;
}

// One check of --model for both commands: the same message naming the file and exit 2.
// `mapfw submit` makes it before it connects: no coordinator listens on port 1 and the
// empty token file would fail with exit 4, so exit 2 shows that nothing was tried first.
TEST(ModelCli, EvalAndSubmitRefuseAMissingWeightFileAlike) {
  const fs::path d = temp_dir("missing");
  const std::string missing = (d / "absent.mfw").string();
  const std::string message = "--model " + missing + ": cannot open the weight file";
  CommandResult r = run("eval --family random --count 1 --agents 2 --max-steps 4 --solver mapfw-fast --model " + missing);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
  r = run("submit --coordinator 127.0.0.1:1 --token-file /dev/null --family random --count 1 --agents 2 --solver mapfw-fast --model " +
          missing);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
}
}  // namespace mapfw

namespace mapfw {

TEST(ModelCli, DatasetDdgWritesShardsTheInspectorReadsAndRefusesBadInput) {
  const fs::path d = temp_dir("ddg");
  const std::string tiny = std::string(MAPFW_SOURCE_DIR) + "/models/tiny/model.mfw";
  const std::string common = " --families random --maps 1 --agents 16 --steps 32 --probe-every 8 --label-steps 8"
                             " --probe-ms 60000 --label-ms 60000 --expert-iterations 100 --threads 1";
  CommandResult r = test::run_mapfw_split("dataset ddg --model " + tiny + common + " --out " + (d / "ok").string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("instances rolled out"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("\"divergences_per_instance\""), std::string::npos) << r.out;
  const CommandResult ins = run("dataset inspect " + (d / "ok" / "shard-00000.mapfw").string() + " --json");
  ASSERT_EQ(ins.code, 0) << ins.out;
  EXPECT_NE(ins.out.find("\"episodes\":1"), std::string::npos) << "tiny fails 16 agents in 32 steps here\n" << ins.out;

  // The same folder again: it holds shards already.
  r = run("dataset ddg --model " + tiny + common + " --out " + (d / "ok").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("already holds shard files"), std::string::npos) << r.out;
  // A weight file that is not there, and one that is not a weight file: named, exit 2.
  for (const std::string& bad : {(d / "missing.mfw").string(), tiny.substr(0, tiny.size() - 9) + "train.log"}) {
    r = run("dataset ddg --model " + bad + common + " --out " + (d / "bad").string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("--model: " + bad), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(d / "bad")) << "nothing is written before the model loads";
  // An instance the map cannot hold.
  r = run("dataset ddg --model " + tiny + " --families puzzles --maps 1 --agents 40 --out " + (d / "big").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("40"), std::string::npos) << r.out;
}

}  // namespace mapfw
