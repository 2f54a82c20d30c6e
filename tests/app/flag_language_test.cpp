// One flag language across the commands, as a user meets it: defaults in --help, a typo'd
// command answered with the nearest one, range errors in words, usage errors exit 2, and the
// solver grammar listed whole.
#include <gtest/gtest.h>

#include <string>

#include "cli_runner.hpp"

namespace mapfw::test {
namespace {

TEST(FlagLanguage, HelpShowsEveryDefault) {
  const auto serve = run_mapfw("serve --help");
  EXPECT_EQ(serve.code, 0) << serve.out;
  for (const char* shown : {"50051", "9464", "30000", "5000", "127.0.0.1", "--read-connections INT:INT in [0 - 64]=4"})
    EXPECT_NE(serve.out.find(shown), std::string::npos) << shown << "\n" << serve.out;
  const auto work = run_mapfw("work --help");
  EXPECT_EQ(work.code, 0) << work.out;
  EXPECT_NE(work.out.find("--threads INT=1"), std::string::npos) << work.out;
  EXPECT_NE(work.out.find("mapfw-worker-cache"), std::string::npos) << work.out;
  const auto eval = run_mapfw("eval --help");
  EXPECT_NE(eval.out.find("--time-limit-ms INT=1000"), std::string::npos) << eval.out;
  EXPECT_NE(eval.out.find("--max-steps INT:INT in [1 - 1000000]=128"), std::string::npos) << eval.out;
}

TEST(FlagLanguage, AnUnknownCommandSuggestsTheNearestOne) {
  const auto evl = run_mapfw("evl --suite quick");
  EXPECT_EQ(evl.code, 2) << evl.out;
  EXPECT_NE(evl.out.find("did you mean eval?"), std::string::npos) << evl.out;
  const auto gne = run_mapfw("dataset gne --out x");
  EXPECT_EQ(gne.code, 2) << gne.out;
  EXPECT_NE(gne.out.find("did you mean generate?"), std::string::npos) << gne.out;
  const auto far = run_mapfw("xyzzy");
  EXPECT_EQ(far.code, 2) << far.out;
  EXPECT_EQ(far.out.find("did you mean"), std::string::npos) << far.out;
}

TEST(FlagLanguage, RangeErrorsSayTheBoundInWords) {
  const auto r = run_mapfw("eval --family random --count 1 --agents 2 --max-steps 0");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--max-steps: Value 0 not in range 1 to 1000000"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("e+308"), std::string::npos) << r.out;
  const auto lease = run_mapfw("serve --db x.sqlite --lease-ms -5");  // CLI11's PositiveNumber said 1.79769e+308
  EXPECT_EQ(lease.code, 2) << lease.out;
  EXPECT_NE(lease.out.find("--lease-ms: '-5': must be above 0"), std::string::npos) << lease.out;
  EXPECT_EQ(lease.out.find("e+308"), std::string::npos) << lease.out;
}

TEST(FlagLanguage, AModelSolverWithoutAModelIsAUsageError) {
  const auto r = run_mapfw("eval --family random --count 1 --agents 2 --solver mapfw-fast");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--model"), std::string::npos) << r.out;
}

TEST(FlagLanguage, ListSolversGivesTheWholeGrammar) {
  const auto r = run_mapfw("eval --list-solvers");
  EXPECT_EQ(r.code, 0) << r.out;
  for (const char* part : {"+sample", "+shield", "mapfw-slowH", "mapfw-thinkH", "NAME:key=value"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
}

// What one command writes, the next reads: `mapfw replay --plan` takes `mapfw solve --out`'s plan.
TEST(FlagLanguage, ReplayReadsThePlanSolveWrites) {
  TempDir dir;
  const std::string movingai = std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai/";
  const std::string instance = "--map " + movingai + "random-32-32-10.map --scen " + movingai +
                               "random-32-32-10-random-1.scen --agents 20";
  const auto solve = run_mapfw_split("solve " + instance + " --solver lacam --first-only --json --out " + dir.file("plan.txt"));
  ASSERT_EQ(solve.code, 0) << solve.err;
  const auto replay = run_mapfw_split("replay " + instance + " --plan " + dir.file("plan.txt") + " --json");
  ASSERT_EQ(replay.code, 0) << replay.err;
  EXPECT_NE(replay.out.find("\"csr\":1.0"), std::string::npos) << replay.out;
  // An instance sampled by seed from a maps.yaml, as solve makes it without --scen, replays too
  // (replay once required a --scen and a .map).
  const std::string maps = std::string(MAPFW_SHARED_DIR) + "/data/maps/random/maps.yaml";
  const std::string sampled = "--map " + maps + " --map-name " + "validation-random-seed-000 --agents 8 --seed 3";
  const auto solved = run_mapfw_split("solve " + sampled + " --solver lacam --first-only --json --out " + dir.file("sampled.txt"));
  ASSERT_EQ(solved.code, 0) << solved.err;
  const auto sampled_replay = run_mapfw_split("replay " + sampled + " --plan " + dir.file("sampled.txt") + " --json");
  ASSERT_EQ(sampled_replay.code, 0) << sampled_replay.err;
  EXPECT_NE(sampled_replay.out.find("\"csr\":1.0"), std::string::npos) << sampled_replay.out;
  // Another seed is another instance: the plan does not bring its agents to their goals.
  const auto other_seed = run_mapfw_split("replay --map " + maps + " --map-name validation-random-seed-000 --agents 8 --seed 4 --plan " +
                                          dir.file("sampled.txt") + " --json");
  EXPECT_EQ(other_seed.out.find("\"csr\":1.0"), std::string::npos) << other_seed.out << other_seed.err;
  const auto both = run_mapfw("replay " + instance + " --seed 3 --plan " + dir.file("plan.txt"));
  EXPECT_EQ(both.code, 2) << both.out;
  const auto neither = run_mapfw("replay " + instance);
  EXPECT_EQ(neither.code, 2) << neither.out;
  EXPECT_NE(neither.out.find("give --actions FILE or --plan FILE"), std::string::npos) << neither.out;
}

// `mapfw solve` shows the anytime search's progress on a terminal, as lacam3's -v does (the first
// solution, then each improvement with the lower bound and the time), and is quiet in a pipe.
TEST(FlagLanguage, SolveShowsItsProgressOnATerminalOnly) {
  const std::string movingai = std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai/";
  const std::string args = "solve --map " + movingai + "random-32-32-10.map --scen " + movingai +
                           "random-32-32-10-random-1.scen --agents 100 --solver lacam --time-limit-ms 500";
  // script(1) gives the command a terminal; its output is the terminal's.
  const auto tty = run_shell("script -qec '" + mapfw_binary() + " " + args + "' /dev/null");
  EXPECT_EQ(tty.code, 0) << tty.out;
  EXPECT_NE(tty.out.find("first solution: SoC "), std::string::npos) << tty.out;
  EXPECT_NE(tty.out.find("(lower bound "), std::string::npos) << tty.out;
  const auto pipe = run_mapfw(args);
  EXPECT_EQ(pipe.code, 0) << pipe.out;
  EXPECT_EQ(pipe.out.find("first solution:"), std::string::npos) << pipe.out;
}

// The seed of the first generated map is --map-seed in every command that generates maps (eval,
// submit, dataset, gen-maps, solve); gen-maps called it --seed, which stays as its older spelling.
TEST(FlagLanguage, TheMapSeedHasOneNameEverywhere) {
  TempDir dir;
  const auto common = run_mapfw("gen-maps --family random --count 2 --map-seed 7 --out " + dir.file("common"));
  ASSERT_EQ(common.code, 0) << common.out;
  const auto older = run_mapfw("gen-maps --family random --count 2 --seed 7 --out " + dir.file("older"));
  ASSERT_EQ(older.code, 0) << older.out;
  const auto other = run_mapfw("gen-maps --family random --count 2 --map-seed 8 --out " + dir.file("other"));
  ASSERT_EQ(other.code, 0) << other.out;
  const std::string maps = read_file_bytes(dir.file("common") + "/maps.yaml");
  ASSERT_FALSE(maps.empty());
  EXPECT_EQ(read_file_bytes(dir.file("older") + "/maps.yaml"), maps) << "--seed is --map-seed's older spelling";
  EXPECT_NE(read_file_bytes(dir.file("other") + "/maps.yaml"), maps) << "the seed is read";
  const auto help = run_mapfw("gen-maps --help");
  EXPECT_NE(help.out.find("--map-seed"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("older spelling"), std::string::npos) << help.out;
  // eval names the maps it generates as gen-maps does: the same first map for the same --map-seed.
  const std::string first_map = maps.substr(0, maps.find('\n'));
  const auto eval = run_mapfw("eval --family random --count 1 --map-seed 7 --agents 2 --solver greedy --json");
  ASSERT_EQ(eval.code, 0) << eval.out;
  const std::string first_name = first_map.substr(0, first_map.find(':'));
  EXPECT_NE(eval.out.find("\"map\":\"" + first_name + "\""), std::string::npos) << first_map << "\n" << eval.out;
  // solve takes it too: the map it generates with --map-seed 7 is gen-maps' first one (the
  // instance still sampled by --seed), so both give the same plan's cost.
  const std::string solve = "solve --agents 6 --seed 3 --solver pibt --json ";
  const auto generated = run_mapfw_split(solve + "--family random --map-seed 7");
  ASSERT_EQ(generated.code, 0) << generated.err;
  const auto from_file = run_mapfw_split(solve + "--map " + dir.file("common") + "/maps.yaml");
  ASSERT_EQ(from_file.code, 0) << from_file.err;
  const auto soc = [](const std::string& out) { return out.substr(out.find("\"soc\":"), 16); };
  EXPECT_EQ(soc(generated.out), soc(from_file.out)) << generated.out << "\n" << from_file.out;
  // With a map file there is no map to seed: refused, not ignored.
  const auto cannot = run_mapfw(solve + "--map " + dir.file("common") + "/maps.yaml --map-seed 7");
  EXPECT_EQ(cannot.code, 2) << cannot.out;
  EXPECT_NE(cannot.out.find("--map-seed requires --family"), std::string::npos) << cannot.out;
}

}  // namespace
}  // namespace mapfw::test
