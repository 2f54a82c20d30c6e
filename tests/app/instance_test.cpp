// `mapfw instance` as a user runs it: --json gives exactly core's make_instance
// (POGEMA's draws), the table lists every agent, what cannot be placed is an
// error naming map, agents and seed, and bad option sets are refused.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>

#include "cli_runner.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"

namespace mapfw::test {
namespace {

const std::string kMaps = std::string(MAPFW_SHARED_DIR) + "/data/maps/";

nlohmann::json cells_json(const Grid& g, const std::vector<CellId>& cells) {
  nlohmann::json out = nlohmann::json::array();
  for (CellId v : cells) out.push_back({g.cell(v).row, g.cell(v).col});
  return out;
}

TEST(InstanceCommand, HelpNamesItsOptions) {
  const auto r = run_mapfw("instance --help");
  EXPECT_EQ(r.code, 0) << r.out;
  for (const char* option : {"--map", "--maps", "--map-name", "--agents", "--seed", "--json"})
    EXPECT_NE(r.out.find(option), std::string::npos) << option << "\n" << r.out;
  EXPECT_NE(run_mapfw("--help").out.find("instance"), std::string::npos);
}

TEST(InstanceCommand, JsonIsCoresInstanceForPoolsAndFreePlacement) {
  for (const auto& [file, name, agents, seed] :
       {std::tuple<std::string, std::string, int, uint64_t>{"warehouse/maps.yaml", "wfi_warehouse", 40, 7},
        {"random/maps.yaml", "validation-random-seed-017", 32, 0},
        {"random/maps.yaml", "validation-random-seed-017", 32, 123456789012ULL}}) {
    const auto r = run_mapfw_split("instance --maps " + kMaps + file + " --map-name " + name + " --agents " +
                                   std::to_string(agents) + " --seed " + std::to_string(seed) + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    MapSpec map;
    for (auto& m : read_maps_yaml(kMaps + file))
      if (m.name == name) map = m;
    const Instance inst = make_instance(map, agents, seed);
    const nlohmann::json expected = {{"starts", cells_json(map.grid, inst.starts)}, {"goals", cells_json(map.grid, inst.goals)}};
    EXPECT_EQ(nlohmann::json::parse(r.out), expected) << r.out;
    EXPECT_EQ(r.out.rfind("{\"starts\":[[", 0), 0u) << r.out;  // starts first, as documented
  }
}

TEST(InstanceCommand, TableListsEveryAgent) {
  const auto r = run_mapfw_split("instance --map " + kMaps + "movingai/empty-8-8.map --agents 3 --seed 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("start row"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 agents, seed 1, instance scheme pogema-numpy"), std::string::npos) << r.out;
  const MapSpec map{"empty-8-8", read_movingai_map(kMaps + "movingai/empty-8-8.map")};
  const Instance inst = make_instance(map, 3, 1);
  const Cell s = map.grid.cell(inst.starts[2]), g = map.grid.cell(inst.goals[2]);
  // The last agent's row: index, start row and col, goal row and col.
  std::istringstream lines(r.out);
  bool found = false;
  for (std::string line; std::getline(lines, line);) {
    std::istringstream fields(line);
    std::string a, sr, sc, gr, gc;
    if (fields >> a >> sr >> sc >> gr >> gc && a == "2")
      found = sr == std::to_string(s.row) && sc == std::to_string(s.col) && gr == std::to_string(g.row) &&
              gc == std::to_string(g.col);
  }
  EXPECT_TRUE(found) << r.out;
}

TEST(InstanceCommand, WhatCannotBePlacedNamesMapAgentsAndSeed) {
  const auto r = run_mapfw_split("instance --map " + kMaps + "puzzles/maps.yaml --agents 13 --seed 4");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(r.out.empty()) << r.out;
  for (const char* part : {"'puzzle-00'", "13 agents", "seed 4"}) EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
  const auto pools = run_mapfw_split("instance --maps " + kMaps + "warehouse/maps.yaml --agents 193 --seed 0");
  EXPECT_EQ(pools.code, 2);
  for (const char* part : {"'wfi_warehouse'", "193 agents", "seed 0"}) EXPECT_NE(pools.err.find(part), std::string::npos) << pools.err;
}

TEST(InstanceCommand, RefusesBadOptionSets) {
  const std::string map = kMaps + "movingai/empty-8-8.map";
  EXPECT_NE(run_mapfw("instance --map " + map + " --map-name x --agents 2 --seed 0").code, 0);
  EXPECT_NE(run_mapfw("instance --map " + map + " --maps " + map + " --agents 2 --seed 0").code, 0);
  const auto neither = run_mapfw("instance --agents 2 --seed 0");
  EXPECT_EQ(neither.code, 2) << neither.out;
  EXPECT_NE(neither.out.find("--map FILE or --maps FILE"), std::string::npos) << neither.out;
  const auto missing = run_mapfw("instance --maps " + kMaps + "random/maps.yaml --map-name nope --agents 2 --seed 0");
  EXPECT_EQ(missing.code, 2) << missing.out;
  EXPECT_NE(missing.out.find("nope"), std::string::npos) << missing.out;
  EXPECT_NE(run_mapfw("instance --map " + map + " --agents 0 --seed 0").code, 0);
}

}  // namespace
}  // namespace mapfw::test
