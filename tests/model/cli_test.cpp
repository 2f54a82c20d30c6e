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
  const std::string hash = mapfw::model::read_weights(file).content_hash();
  EXPECT_NE(r.out.find(hash), std::string::npos) << r.out;
  r = run("model info " + file);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("178115"), std::string::npos) << r.out;  // tiny's parameter count
  EXPECT_NE(r.out.find(hash), std::string::npos) << r.out;

  r = run("eval --family random --count 2 --seed 0 --agents 4 --max-steps 12 --threads 1 --model " + file +
          " --solver mapfw-fast,slow:2,thinking:2+sample --json");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* name : {"mapfw-fast", "mapfw-slow2", "mapfw-think2+sample"})
    EXPECT_NE(r.out.find(name), std::string::npos) << name << "\n" << r.out;
  EXPECT_NE(r.out.find(hash), std::string::npos) << "the model hash is recorded with the episodes\n" << r.out;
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
  // Flip one byte in the middle of the data: the content hash catches it.
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(file) / 2));
    f.put('\x7f');
  }
  r = run("eval --family random --count 1 --agents 2 --max-steps 4 --solver mapfw-fast --model " + file);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("content hash mismatch"), std::string::npos) << r.out;
  r = run("model info " + file);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find(file), std::string::npos) << r.out;
}
}  // namespace mapfw
