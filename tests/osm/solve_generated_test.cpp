// Maps from both presets load into the simulator and LaCAM* solves them with 64 agents.
#include <gtest/gtest.h>

#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/osm/map_set.hpp"
#include "mapfw/solvers/solvers.hpp"
#include "osm_test_util.hpp"

using namespace mapfw;
using namespace mapfw::osm;

namespace {
void solve_each(const std::string& maps_yaml, int max_maps) {
  const std::vector<MapSpec> maps = load_maps(maps_yaml);
  ASSERT_FALSE(maps.empty());
  for (int i = 0; i < std::min<int>(max_maps, static_cast<int>(maps.size())); ++i) {
    const MapSpec& map = maps[i];
    const Instance inst = make_instance(map, 64, 0);
    ASSERT_EQ(inst.size(), 64);
    check_instance(map.grid, inst, map.name);
    solvers::SolveOptions options;
    options.time_limit_ms = 30000;
    options.anytime = false;
    const solvers::SolveResult result = solvers::solve_lacam(map.grid, inst, options);
    ASSERT_TRUE(result.solved()) << map.name << ": " << result.status;
    // Replay the plan through the simulator: every agent must end on its goal.
    Simulator sim(map.grid, inst, SimConfig{OnTarget::Nothing, static_cast<int>(result.solution.size()) + 1});
    for (size_t t = 1; t < result.solution.size(); ++t) {
      std::vector<Action> actions(inst.size());
      for (int a = 0; a < inst.size(); ++a)
        actions[a] = static_cast<Action>(map.grid.action_between(result.solution[t - 1][a], result.solution[t][a]));
      sim.step(actions);
    }
    EXPECT_TRUE(sim.all_on_goal()) << map.name;
  }
}
}  // namespace

TEST(OsmSolveGenerated, PaperPresetHelsinki) {
  GenerateOptions o = GenerateOptions::for_preset(Preset::Paper);
  MapSetOptions out;
  out.out_dir = osm_test::fresh_dir("solve_paper");
  out.max_tiles = 2;
  const MapSetSummary s = write_map_set(osm_test::data("helsinki.osm.pbf"), o, out);
  solve_each(s.maps_yaml, 2);
}

TEST(OsmSolveGenerated, RoadsPresetKarhula) {
  // The release's 12 m cells make 3 km tiles, larger than any extract we ship, so the
  // roads rules run here at 4 m per cell on 128-cell tiles (512 m), with a lower
  // free-ratio floor for this suburb's sparse streets.
  GenerateOptions o = GenerateOptions::for_preset(Preset::Roads);
  o.resolution_m = 4;
  o.tile = 128;
  o.stride = 64;
  o.filter.min_free = 0.10;
  o.filter.min_coverage = 0.5;
  MapSetOptions out;
  out.out_dir = osm_test::fresh_dir("solve_roads");
  out.max_tiles = 2;
  const MapSetSummary s = write_map_set(osm_test::data("karhula.osm.pbf"), o, out);
  solve_each(s.maps_yaml, 2);
}
