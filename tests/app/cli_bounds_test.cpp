// Every command's counts, ranges and lists are bounded (app/cli_util.hpp, Bound): a value no
// input could justify is a usage error, exit 2, naming the option and the bound, before any
// memory is sized from it (each command runs under a 2 GB address-space limit, so a reserve
// of gigabytes before the check fails the test), and --help states the bound.
#include <gtest/gtest.h>

#include <string>

#include "cli_runner.hpp"

namespace mapfw::test {
namespace {

const std::string kMap = std::string(MAPFW_SHARED_DIR) + "/data/maps/mazes/maps.yaml";

// `mapfw ARGS` with at most 2 GB of address space.
CommandResult bounded_run(const std::string& args) { return run_shell("ulimit -v 2000000; " + mapfw_binary() + " " + args); }

void expect_usage_error(const std::string& args, const std::string& says) {
  const CommandResult r = bounded_run(args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
  EXPECT_NE(r.out.find(says), std::string::npos) << args << "\n" << r.out;
}

TEST(CommandBounds, CountsOutsideTheirBoundAreUsageErrors) {
  // instance --agents 2147483647 once reserved 16 GB before it refused.
  expect_usage_error("instance --maps " + kMap + " --seed 0 --agents 2147483647", "not in range 1 to 100000");
  expect_usage_error("gen-maps --family random --count 2000000000 --out /nonexistent", "not in range 1 to 100000");
  expect_usage_error("dataset generate --maps 2000000000 --out /nonexistent", "not in range 1 to 100000");
  expect_usage_error("dataset generate --count 2000000000 --out /nonexistent", "not in range 1 to 100000");
  // --seeds is a list there too now; the count older mapfw read is refused before anything is sized.
  expect_usage_error("dataset generate --seeds 2000000000 --out /nonexistent", "--seeds 2000000000: a list of instance seeds");
  expect_usage_error("solve --family random --agents 2147483647", "not in range 1 to 100000");
}

TEST(CommandBounds, ListsAndRangesAreCountedBeforeTheyAreExpanded) {
  // --seeds 0-2147483647 once allocated gigabytes (and its loop overflowed at INT_MAX).
  expect_usage_error("eval --family random --count 1 --solver greedy --seeds 0-2147483647", "holds more than 100000 values");
  expect_usage_error("eval --family random --count 1 --solver greedy --agents 8,16,2000000", "'2000000' lies outside 1..100000");
  expect_usage_error("eval --family random --count 1 --solver greedy --seeds -5", "'-5' lies outside 0..2147483647");
  expect_usage_error("dataset generate --agents 1-2147483647 --out /nonexistent", "--agents: '1-2147483647' lies outside");
}

TEST(CommandBounds, HelpStatesTheBounds) {
  const CommandResult instance = run_mapfw("instance --help");
  EXPECT_NE(instance.out.find("[1 - 100000]"), std::string::npos) << instance.out;
  const CommandResult eval = run_mapfw("eval --help");
  EXPECT_NE(eval.out.find("(each 0..2147483647, at most 100000 values)"), std::string::npos) << eval.out;
  EXPECT_NE(eval.out.find("(each 1..100000, at most 100000 values)"), std::string::npos) << eval.out;
}

}  // namespace
}  // namespace mapfw::test
