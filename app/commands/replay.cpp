// mapfw replay: run a joint-action sequence, or the plan file `mapfw solve --out` writes, through
// the simulator.
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/plan.hpp"
#include "mapfw/core/scen_io.hpp"
#include "mapfw/core/simulator.hpp"

namespace {

struct Options {
  std::string map, map_name, scen, actions, plan;
  int agents = 0;
  uint64_t seed = 0;
  int max_steps = 0;
  bool finish = false;
  bool json = false;
};

// The joint actions of a plan file (lacam3's `solution=` format or JSON paths, as `mapfw solve
// --out` and `mapfw validate` read it): each agent's move between consecutive configurations.
std::vector<std::vector<mapfw::Action>> plan_actions(const mapfw::Grid& grid, const std::string& path, int agents) {
  const mapfw::Solution plan = mapfw::read_plan(grid, path);
  std::vector<std::vector<mapfw::Action>> steps;
  for (size_t t = 0; t + 1 < plan.size(); ++t) {
    if (static_cast<int>(plan[t].size()) != agents || static_cast<int>(plan[t + 1].size()) != agents)
      throw mapfw::InputError(path, 0, "timestep " + std::to_string(t) + " has " + std::to_string(plan[t].size()) +
                                           " agents, not --agents " + std::to_string(agents));
    auto& step = steps.emplace_back();
    for (int i = 0; i < agents; ++i) {
      const int a = grid.action_between(plan[t][i], plan[t + 1][i]);
      if (a < 0)
        throw mapfw::InputError(path, 0, "agent " + std::to_string(i) + " jumps between timesteps " + std::to_string(t) +
                                             " and " + std::to_string(t + 1));
      step.push_back(static_cast<mapfw::Action>(a));
    }
  }
  return steps;
}

void run(const Options& o) {
  const mapfw::MapSpec map = mapfw::app::pick_map(o.map, "--map", o.map_name);
  const mapfw::Grid& grid = map.grid;
  // The instance as `mapfw solve` and `mapfw tokens` make it: the first N rows of --scen, or
  // sampled by --seed, so that a plan solve wrote for a sampled instance replays too.
  const mapfw::Instance inst = o.scen.empty() ? mapfw::make_instance(map, o.agents, o.seed)
                                              : mapfw::instance_from_scen(grid, mapfw::read_scen(o.scen), o.agents, o.scen);
  const auto steps = o.plan.empty() ? mapfw::app::read_joint_actions(o.actions, o.agents) : plan_actions(grid, o.plan, o.agents);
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
  cmd->add_option("--map", opts->map, "MovingAI .map file or maps.yaml")->required()->check(CLI::ExistingFile);
  cmd->add_option("--map-name", opts->map_name, "map to use from a maps.yaml (default: the first)");
  auto* scen = cmd->add_option("--scen", opts->scen, "MovingAI .scen file (first N rows); without it the instance is sampled by --seed")
                   ->check(CLI::ExistingFile);
  cmd->add_option("--seed", opts->seed, "instance seed when there is no --scen (as `mapfw solve --seed` samples it)")
      ->capture_default_str()
      ->excludes(scen);
  cmd->add_option("--agents", opts->agents, "number of agents N")->required()->check(mapfw::app::within(mapfw::app::kAgentsBound));
  auto* actions = cmd->add_option("--actions", opts->actions, "one line per step: N digits 0-4 or N space-separated actions");
  auto* plan = cmd->add_option("--plan", opts->plan, "a plan file instead: what `mapfw solve --out` writes")->excludes(actions);
  actions->excludes(plan);
  cmd->callback([opts, actions, plan] {
    if (actions->count() + plan->count() == 0) throw mapfw::app::CommandFailed("give --actions FILE or --plan FILE", mapfw::ExitCode::Usage);
    run(*opts);
  });
  cmd->add_option("--max-steps", opts->max_steps, "horizon (default: the number of lines)");
  cmd->add_flag("--finish", opts->finish, "on_target=finish: agents leave at their goal");
  cmd->add_flag("--json", opts->json, "print one JSON object");
}, 40});

}  // namespace
