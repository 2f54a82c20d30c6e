// mapfw instance: the starts and goals of one seeded instance, as POGEMA draws
// them (core's make_instance), as a table or as JSON, so that an episode can be
// checked against POGEMA's or another tool's cell by cell.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/eval/text_table.hpp"

namespace {

struct Options {
  std::string map, maps, map_name;
  int agents = 0;
  uint64_t seed = 0;
  bool json = false;
};

void run(const Options& o) {
  const mapfw::MapSpec map = o.map.empty() ? mapfw::app::pick_map(o.maps, "--maps", o.map_name)
                                           : mapfw::app::pick_map(o.map, "--map", o.map_name);
  mapfw::Instance inst;
  try {
    inst = mapfw::make_instance(map, o.agents, o.seed);
  } catch (const std::invalid_argument& e) {
    throw mapfw::app::CommandFailed(e.what(), mapfw::ExitCode::Usage);
  }
  const mapfw::Grid& g = map.grid;
  if (o.json) {
    // Keys in the documented order: starts, then goals.
    nlohmann::ordered_json starts = nlohmann::ordered_json::array(), goals = nlohmann::ordered_json::array();
    for (int i = 0; i < inst.size(); ++i) {
      const mapfw::Cell s = g.cell(inst.starts[i]), t = g.cell(inst.goals[i]);
      starts.push_back({s.row, s.col});
      goals.push_back({t.row, t.col});
    }
    std::cout << nlohmann::ordered_json{{"starts", starts}, {"goals", goals}}.dump() << "\n";
    return;
  }
  std::vector<std::vector<std::string>> cells = {{"agent", "start row", "start col", "goal row", "goal col"}};
  for (int i = 0; i < inst.size(); ++i) {
    const mapfw::Cell s = g.cell(inst.starts[i]), t = g.cell(inst.goals[i]);
    cells.push_back({std::to_string(i), std::to_string(s.row), std::to_string(s.col), std::to_string(t.row),
                     std::to_string(t.col)});
  }
  std::cout << mapfw::eval::format_text_table(cells, "rrrrr");
  std::cout << map.name << " (" << g.rows() << " x " << g.cols() << "), " << inst.size() << " agents, seed " << o.seed
            << ", instance scheme " << mapfw::kInstanceScheme << "\n";
}

const bool registered = mapfw::app::register_command({"instance", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand(
      "instance", "Print the starts and goals POGEMA draws for a map, agent count and seed ([row, col], row 0 on top)");
  auto* map = cmd->add_option("--map", opts->map, "one map: a .map file or an ASCII maps.yaml (its first map)");
  auto* maps = cmd->add_option("--maps", opts->maps, "a maps.yaml (or .map) file; pick one with --map-name");
  map->excludes(maps);
  cmd->add_option("--map-name", opts->map_name, "map inside --maps (default: the first)")->needs(maps);
  cmd->add_option("--agents", opts->agents, "number of agents")->required()->check(mapfw::app::within(mapfw::app::kAgentsBound));
  cmd->add_option("--seed", opts->seed, "instance seed (POGEMA's GridConfig.seed)")->required();
  cmd->add_flag("--json", opts->json, "print {\"starts\":[[row,col],...],\"goals\":[[row,col],...]}");
  cmd->callback([opts, map, maps] {
    if (map->count() == 0 && maps->count() == 0) throw mapfw::app::CommandFailed("give --map FILE or --maps FILE", mapfw::ExitCode::Usage);
    run(*opts);
  });
}, 37});

}  // namespace
