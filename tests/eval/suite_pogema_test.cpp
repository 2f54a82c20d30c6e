// The published configs (data/configs/*) read as they are.
#include <gtest/gtest.h>

#include "mapfw/core/map_io.hpp"
#include "mapfw/eval/suite.hpp"
#include "test_files.hpp"

namespace mapfw::eval {
namespace {

const std::string kConfigs = std::string(MAPFW_SHARED_DIR) + "/data/configs";
const std::string kMaps = std::string(MAPFW_SHARED_DIR) + "/data/maps";

TEST(PogemaConfig, MapfGptRandomUsesItsSiblingMapsYaml) {
  const Suite s = load_suite(kConfigs + "/mapf-gpt-eval/01-random/01-random.yaml");
  ASSERT_EQ(s.families.size(), 1u);
  const SuiteFamily& f = s.families[0];
  EXPECT_EQ(f.name, "random");
  ASSERT_EQ(f.maps.size(), 128u);
  EXPECT_EQ(f.maps.front().name, "validation-random-seed-000");
  EXPECT_EQ(f.maps.back().name, "validation-random-seed-127");
  EXPECT_EQ(f.agents, (std::vector<int>{8, 16, 24, 32, 48, 64}));
  EXPECT_EQ(f.seeds, std::vector<uint64_t>{0});
  EXPECT_EQ(f.sim.max_steps, 128);
  EXPECT_EQ(f.sim.on_target, OnTarget::Nothing);
  EXPECT_EQ(f.episodes(), 768u);  // reference/mapf-gpt.md §5.2
  EXPECT_EQ(s.solvers, (std::vector<std::string>{"MAPF-GPT-2M", "MAPF-GPT-6M"}));
}

TEST(PogemaConfig, WarehouseSweepsSeedsOnTheMapWithPools) {
  const Suite s = load_suite(kConfigs + "/mapf-gpt-eval/03-warehouse/03-warehouse.yaml");
  const SuiteFamily& f = s.families.at(0);
  EXPECT_EQ(f.name, "warehouse");
  ASSERT_EQ(f.maps.size(), 1u);
  EXPECT_EQ(f.maps[0].name, "wfi_warehouse");
  EXPECT_TRUE(f.maps[0].has_pools);
  EXPECT_EQ(f.seeds.size(), 128u);
  EXPECT_EQ(f.seeds.back(), 127u);
  EXPECT_EQ(f.episodes(), 768u);
}

TEST(PogemaConfig, MapfWorldSuitesMapTheirMethodsAndNeedTheMapsGiven) {
  const std::string cfg = kConfigs + "/mapf-world-suites/01-random.yaml";
  try {
    load_suite(cfg);
    FAIL() << "expected MissingInput: the release ships no maps.yaml for 01-random";
  } catch (const MissingInput& e) {
    EXPECT_NE(std::string(e.what()).find("validation-random-seed-000"), std::string::npos) << e.what();
  }
  SuiteOptions opts;
  opts.map_files.push_back(kMaps + "/random/maps.yaml");
  const Suite s = load_suite(cfg, opts);
  EXPECT_EQ(s.families.at(0).maps.size(), 128u);
  EXPECT_EQ(s.families.at(0).agents, std::vector<int>{96});
  EXPECT_EQ(s.solvers, (std::vector<std::string>{"mapfw-fast", "mapfw-slow"}));
  const Suite narrow = load_suite(kConfigs + "/mapf-world-suites/08-narrow/08-narrow.yaml");
  EXPECT_EQ(narrow.families.at(0).name, "narrow");
  EXPECT_EQ(narrow.families.at(0).agents, std::vector<int>{512});
  EXPECT_EQ(narrow.families.at(0).maps.at(0).grid.rows(), 36);
  EXPECT_EQ(narrow.solvers, (std::vector<std::string>{"mapfw-slow", "mapfw-fast"}));
}

TEST(PogemaConfig, MovingAiTilesComeFromCroppedCityMaps) {
  // The published 04-movingai config names eight cities; we hold three of them.
  SuiteOptions opts;
  opts.vars["maps_dir"] = kMaps + "/movingai_street";
  opts.crop = 64;
  try {
    load_suite(kConfigs + "/mapf-gpt-eval/04-movingai/04-movingai.yaml", opts);
    FAIL() << "expected MissingInput for the cities we lack";
  } catch (const MissingInput& e) {
    EXPECT_NE(std::string(e.what()).find("London_2_256_00"), std::string::npos) << e.what();
  }
  // The same config restricted to the cities at hand, with regex patterns.
  test::TempDir dir;
  const std::string path = dir.write("04-movingai.yaml",
      "environment:\n  name: Environment\n  on_target: nothing\n  max_episode_steps: 256\n"
      "  observation_type: MAPF\n  collision_system: soft\n  seed: 0\n"
      "  num_agents:\n    grid_search: [64, 128]\n"
      "  map_name:\n    grid_search: ['Berlin_1_256_0[0-3]', Paris_1_256_15, Berlin_1_256_00]\n");
  const Suite s = load_suite(path, opts);
  const SuiteFamily& f = s.families.at(0);
  EXPECT_EQ(f.name, "movingai");
  ASSERT_EQ(f.maps.size(), 5u);  // a name matched twice counts once
  EXPECT_EQ(f.maps[4].name, "Paris_1_256_15");
  EXPECT_EQ(f.maps[4].grid.rows(), 64);
  EXPECT_EQ(f.sim.max_steps, 256);
}

TEST(PogemaConfig, UnsupportedSettingsAreRejectedByField) {
  test::TempDir dir;
  std::filesystem::copy_file(kMaps + "/puzzles/maps.yaml", dir.file("maps.yaml"));
  auto error_of = [&](const std::string& env) -> std::string {
    try {
      load_suite(dir.write("c.yaml", "environment:\n  num_agents: 2\n  map_name: puzzle-00\n" + env));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("  collision_system: priority\n").find("c.yaml:4: environment.collision_system"), std::string::npos);
  EXPECT_NE(error_of("  on_target: restart\n").find("environment.on_target"), std::string::npos);
  EXPECT_NE(error_of("  density: 0.3\n").find("environment.density"), std::string::npos);
  EXPECT_NE(error_of("  max_episode_steps: {grid_search: [64, 128]}\n").find("grid_search is supported on"), std::string::npos);
  EXPECT_EQ(error_of("  seed: {grid_search: [3, 4]}\n"), "");
  EXPECT_EQ(load_suite(dir.file("c.yaml")).families.at(0).seeds, (std::vector<uint64_t>{3, 4}));
}

}  // namespace
}  // namespace mapfw::eval
