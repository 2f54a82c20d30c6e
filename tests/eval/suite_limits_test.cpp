// Suites and pogema-toolbox configs built to hurt the reader: ranges that
// overflow, counts and sizes that would be generated before being refused.
// Each must be an InputError naming the file and field, under the allocation cap.
#include <gtest/gtest.h>

#include "allocation_cap.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/eval/suite.hpp"

namespace mapfw::eval {
namespace {

// A one-family suite with the given maps, agents and seeds lines.
std::string suite(const std::string& maps, const std::string& agents = "[4]", const std::string& seeds = "[0]") {
  return "families:\n  - name: f\n    maps: " + maps + "\n    agents: " + agents + "\n    seeds: " + seeds + "\n";
}

void expect_refused(const std::string& text, const std::string& needle) {
  test::AllocationCap cap(size_t{1} << 20);
  try {
    parse_suite(text, "hostile.yaml", "");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hostile.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what() << " (largest allocation asked " << cap.largest_request() << ")";
  }
  EXPECT_LE(cap.largest_request(), size_t{1} << 20);
}

const std::string kSmallMaps = "{generator: random, count: 1}";

TEST(SuiteLimits, RangeEndingAtIntMaxDoesNotOverflow) {
  // `v <= hi; ++v` never ends when hi is INT_MAX (and overflows a signed int): under the
  // allocation cap such a loop ends in bad_alloc instead of taking the machine's memory.
  test::AllocationCap cap(size_t{1} << 20);
  const Suite s = parse_suite(suite(kSmallMaps, "[4]", "{from: 2147483645, to: 2147483647}"), "ok.yaml", "");
  ASSERT_EQ(s.families.size(), 1u);
  EXPECT_EQ(s.families[0].seeds, (std::vector<uint64_t>{2147483645, 2147483646, 2147483647}));
}

TEST(SuiteLimits, GeneratorSeedsPastIntMaxDoNotWrap) {
  // seed + i in int arithmetic overflowed: map 1 of seed 2147483647 is seed 2147483648.
  const Suite s = parse_suite(suite("{generator: random, seed: 2147483647, count: 2}"), "ok.yaml", "");
  ASSERT_EQ(s.families[0].maps.size(), 2u);
  EXPECT_EQ(s.families[0].maps[1].name, "random-seed-2147483648");
}

TEST(SuiteLimits, RangesAndListsAreBounded) {
  expect_refused(suite(kSmallMaps, "[4]", "{from: 0, to: 2000000000}"), "seeds");
  expect_refused(suite(kSmallMaps, "{from: 1, to: 2000000000}"), "agents");
  expect_refused(suite(kSmallMaps, "[4]", "{from: 5, to: 1}"), "smaller");
}

TEST(SuiteLimits, GeneratorCountsAndSizesAreBounded) {
  expect_refused(suite("{generator: random, count: 2000000000}"), "count");
  expect_refused(suite("{generator: random, params: {min_side: 30, max_side: 20}}"), "min_side");
  expect_refused(suite("{generator: random, params: {min_side: 9, max_side: 100000}}"), "max_side");
  expect_refused(suite("{generator: random, params: {min_density: 0.5, max_density: 1.5}}"), "density");
  expect_refused(suite("{generator: mazes, params: {min_side: -3}}"), "min_side");
  expect_refused(suite("{generator: empty, params: {rows: 40000, cols: 40000}}"), "rows");
}

TEST(SuiteLimits, EpisodeProductOfAFamilyIsBounded) {
  // 1 map x 100000 agent counts x 100000 seeds: 10^10 episodes to enumerate.
  expect_refused(suite(kSmallMaps, "{from: 1, to: 100000}", "{from: 0, to: 99999}"), "episodes");
}

TEST(SuiteLimits, HorizonAndAgentCountsAreBounded) {
  expect_refused("horizon: 2000000000\n" + suite(kSmallMaps), "horizon");
  expect_refused(suite(kSmallMaps, "[2000000000]"), "agents");
}

TEST(PogemaConfigLimits, AgentsSeedsAndStepsAreBounded) {
  const std::string head = "environment:\n  map_name: x\n";
  expect_refused(head + "  num_agents: 2000000000\n", "num_agents");
  expect_refused(head + "  num_agents: 4\n  max_episode_steps: 2000000000\n", "max_episode_steps");
}

}  // namespace
}  // namespace mapfw::eval
