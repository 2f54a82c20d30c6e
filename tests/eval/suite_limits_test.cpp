// Suites and pogema-toolbox configs built to hurt the reader: ranges that
// overflow, counts and sizes that would be generated before being refused.
// Each must be an InputError naming the file and field, under the allocation cap.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

// The cell budget is the suite's, not one entry's: what the fuzzer found (775 random maps, then
// another family, then another) grows past it one entry at a time, each under the old per-entry check.
// (A budget of 4 x 1600 cells here stands for the default 2^24, which would make 400 MB of Grids.)
TEST(SuiteLimits, CellBudgetSpansEveryFamilyAndEntry) {
  SuiteOptions options;
  options.max_cells = 4 * 1600;
  const std::string map = "{generator: empty, params: {rows: 40, cols: 40}}";  // 1600 cells
  std::string text = "families:\n";
  for (int i = 0; i < 6; ++i) text += "  - name: f" + std::to_string(i) + "\n    maps: " + map + "\n    agents: [4]\n";
  try {
    parse_suite(text, "hostile.yaml", "", options);
    ADD_FAILURE() << "six families of 1600 cells each were accepted under a budget of 6400";
  } catch (const InputError& e) {
    const std::string what = e.what();
    // Families 0-3 fill the budget; family 4 is the one refused, before its maps are made.
    EXPECT_NE(what.find("hostile.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("families[4]"), std::string::npos) << what;
    EXPECT_NE(what.find("one suite may hold"), std::string::npos) << what;
  }
}

TEST(SuiteLimits, CellBudgetIsTheCallers) {
  SuiteOptions small;
  small.max_cells = 1000;
  const std::string two_maps = "families:\n  - name: f\n    maps:\n      - {generator: empty, params: {rows: 20, cols: 20}}\n"
                               "      - {generator: empty, params: {rows: 20, cols: 30}}\n    agents: [4]\n";
  try {
    parse_suite(two_maps, "budget.yaml", "", small);  // 400 + 600 cells: exactly the budget
  } catch (const std::exception& e) {
    ADD_FAILURE() << "a suite at its budget was refused: " << e.what();
  }
  small.max_cells = 999;
  EXPECT_THROW(parse_suite(two_maps, "budget.yaml", "", small), InputError);
  // Generators are checked before they allocate, warehouses and OSM tiles included.
  test::AllocationCap cap(size_t{1} << 20);
  SuiteOptions tiny;
  tiny.max_cells = 100;
  EXPECT_THROW(parse_suite(suite("{generator: random, count: 10}"), "budget.yaml", "", tiny), InputError);
  EXPECT_THROW(parse_suite(suite("{generator: warehouse, params: {shelf_rows: 200, blocks_per_row: 40, block_length: 50}}"),
                           "budget.yaml", "", tiny),
               InputError);
  EXPECT_LE(cap.largest_request(), size_t{1} << 20);
}

TEST(SuiteLimits, OsmTileSideIsBoundedBeforeTheFileIsRead) {
  // The file does not exist: the size is refused first, naming the field.
  expect_refused(suite("{osm: /nonexistent.osm.pbf, size: 100000}"), "size");
  expect_refused(suite("{osm: /nonexistent.osm.pbf, size: 4096, max_tiles: 2}"), "one suite may hold");
  expect_refused(suite("{osm: /nonexistent.osm.pbf, size: 64, max_tiles: -1}"), "max_tiles");
}

TEST(PogemaConfigLimits, MatchedMapsAreChargedToTheBudget) {
  SuiteOptions tiny;
  tiny.max_cells = 10;
  const std::string dir = ::testing::TempDir() + "/pogema-budget";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/maps.yaml") << "open: |-\n  ......\n  ......\n";
  const std::string config = "environment:\n  map_name: open\n  num_agents: 2\n";
  EXPECT_NO_THROW(parse_suite(config, dir + "/c.yaml", dir));
  try {
    parse_suite(config, dir + "/c.yaml", dir, tiny);
    ADD_FAILURE() << "12 cells accepted under a budget of 10";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("environment.map_name"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mapfw::eval
