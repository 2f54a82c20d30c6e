// mapfw replay: run a joint-action sequence through the simulator.
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/scen_io.hpp"
#include "mapfw/core/simulator.hpp"

namespace {

struct Options {
  std::string map, scen, actions;
  int agents = 0;
  int max_steps = 0;
  bool finish = false;
  bool json = false;
};

void run(const Options& o) {
  const mapfw::Grid grid = mapfw::read_movingai_map(o.map);
  const auto scen = mapfw::read_scen(o.scen);
  const mapfw::Instance inst = mapfw::instance_from_scen(grid, scen, o.agents, o.scen);
  const auto steps = mapfw::app::read_joint_actions(o.actions, o.agents);
  mapfw::SimConfig cfg;
  cfg.on_target = o.finish ? mapfw::OnTarget::Finish : mapfw::OnTarget::Nothing;
  cfg.max_steps = o.max_steps > 0 ? o.max_steps : static_cast<int>(steps.size());
  mapfw::Simulator sim(grid, inst, cfg);
  for (const auto& s : steps) {
    if (sim.done()) break;
    sim.step(s);
  }
  const auto m = sim.metrics();
  if (o.json) {
    nlohmann::json j = {{"csr", m.csr}, {"isr", m.isr}, {"soc", m.soc}, {"makespan", m.makespan}, {"steps", m.steps}};
    auto& pos = j["final_positions"] = nlohmann::json::array();
    for (mapfw::CellId v : sim.positions()) pos.push_back({grid.cell(v).row, grid.cell(v).col});
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "steps " << m.steps << "  CSR " << m.csr << "  ISR " << m.isr << "  SoC " << m.soc << "  makespan " << m.makespan
              << "\n";
  }
}

const bool registered = mapfw::app::register_command({"replay", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("replay", "Run a joint-action file through the simulator and print the episode metrics");
  cmd->add_option("--map", opts->map, "MovingAI .map file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--scen", opts->scen, "MovingAI .scen file (first N rows)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--agents", opts->agents, "number of agents N")->required()->check(mapfw::app::within(mapfw::app::kAgentsBound));
  cmd->add_option("--actions", opts->actions, "one line per step: N digits 0-4 or N space-separated actions")->required();
  cmd->add_option("--max-steps", opts->max_steps, "horizon (default: the number of lines)");
  cmd->add_flag("--finish", opts->finish, "on_target=finish: agents leave at their goal");
  cmd->add_flag("--json", opts->json, "print one JSON object");
  cmd->callback([opts] { run(*opts); });
}, 40});

}  // namespace
