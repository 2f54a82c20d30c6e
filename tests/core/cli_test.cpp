// The `mapfw` binary's core commands, run as a user would.
#include <gtest/gtest.h>

#include "cli_runner.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/scen_io.hpp"

namespace mapfw {
namespace {

namespace fs = std::filesystem;

using test::CommandResult;
CommandResult run(const std::string& args) { return test::run_mapfw(args); }
fs::path temp_dir(const std::string& name) { return test::fresh_temp_dir("mapfw-cli-" + name); }

TEST(Cli, HelpListsCommands) {
  const CommandResult r = run("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* c : {"eval", "gen-maps", "replay", "validate"}) EXPECT_NE(r.out.find(c), std::string::npos) << c;
  EXPECT_EQ(run("eval --help").code, 0);
  EXPECT_NE(run("no-such-command").code, 0);
}

TEST(Cli, GenMapsReplayValidate) {
  const fs::path d = temp_dir("gen");
  CommandResult r = run("gen-maps --family random --count 3 --seed 5 --out " + d.string());
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(fs::exists(d / "maps.yaml"));
  ASSERT_TRUE(fs::exists(d / "random-seed-005.map"));

  // A corridor where agent 0 walks right twice; agent 1 waits on its goal.
  std::ofstream(d / "c.map") << "type octile\nheight 1\nwidth 4\nmap\n....\n";
  std::ofstream(d / "c.scen") << "version 1\n0\tc.map\t4\t1\t0\t0\t2\t0\t2\n0\tc.map\t4\t1\t3\t0\t3\t0\t0\n";
  std::ofstream(d / "actions.txt") << "40\n4 0\n";
  r = run("replay --map " + (d / "c.map").string() + " --scen " + (d / "c.scen").string() + " --agents 2 --actions " +
          (d / "actions.txt").string() + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"csr\":1.0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"final_positions\":[[0,2],[0,3]]"), std::string::npos) << r.out;

  std::ofstream(d / "good.txt") << "solution=\n0:(0,0),(3,0),\n1:(1,0),(3,0),\n2:(2,0),(3,0),\n";
  std::ofstream(d / "bad.txt") << "solution=\n0:(0,0),(3,0),\n1:(2,0),(3,0),\n";
  r = run("validate --map " + (d / "c.map").string() + " --scen " + (d / "c.scen").string() + " --plan " + (d / "good.txt").string());
  EXPECT_EQ(r.code, 0) << r.out;
  r = run("validate --map " + (d / "c.map").string() + " --scen " + (d / "c.scen").string() + " --plan " + (d / "bad.txt").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("jumps"), std::string::npos) << r.out;

  std::ofstream(d / "broken.map") << "type octile\nheight 2\nwidth 4\nmap\n....\n";
  r = run("replay --map " + (d / "broken.map").string() + " --scen " + (d / "c.scen").string() + " --agents 1 --actions " +
          (d / "actions.txt").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("broken.map:6"), std::string::npos) << r.out;
  fs::remove_all(d);
}

TEST(Cli, EvalPrintsTableAndJson) {
  const CommandResult r = run("eval --family random --count 4 --agents 2,4 --solver greedy --json --threads 2");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"solver\":\"greedy\""), std::string::npos);
  EXPECT_NE(r.out.find("CSR"), std::string::npos);
  EXPECT_NE(run("eval --family random --agents 2 --solver nope").code, 0);
  EXPECT_NE(run("eval --family random --agents x").code, 0);
}

}  // namespace
}  // namespace mapfw
