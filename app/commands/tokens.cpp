// mapfw tokens: replay joint actions in the simulator and show one agent's
// 256-token observation at a step, decoded (or as JSON for scripts and tests).
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/plan.hpp"
#include "mapfw/core/scen_io.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/tokens/decoder.hpp"
#include "mapfw/tokens/encoder.hpp"

namespace {

using mapfw::app::CommandFailed;
namespace tk = mapfw::tokens;

struct Options {
  std::string map, map_name, scen, actions, plan;
  int agents = 0, step = 0, agent = 0;
  uint64_t seed = 0;
  bool json = false;
};

// The joint actions of a plan file (lacam3 or JSON paths), after checking it with the validator.
std::vector<std::vector<mapfw::Action>> plan_actions(const mapfw::Grid& grid, const mapfw::Instance& inst,
                                                     const std::string& path) {
  const mapfw::Solution sol = mapfw::read_plan(grid, path);
  const auto violations = mapfw::validate_solution(grid, inst, sol, 1);
  if (!violations.empty()) throw CommandFailed(path + ": " + violations.front().message, mapfw::ExitCode::Usage);
  std::vector<std::vector<mapfw::Action>> steps(sol.size() - 1, std::vector<mapfw::Action>(inst.size()));
  for (size_t t = 0; t + 1 < sol.size(); ++t)
    for (int i = 0; i < inst.size(); ++i)
      steps[t][i] = static_cast<mapfw::Action>(grid.action_between(sol[t][i], sol[t + 1][i]));
  return steps;
}

void run(const Options& o) {
  const mapfw::MapSpec map = mapfw::app::pick_map(o.map, "--map", o.map_name);
  const mapfw::Instance inst = o.scen.empty()
                                   ? mapfw::make_instance(map, o.agents, o.seed)
                                   : mapfw::instance_from_scen(map.grid, mapfw::read_scen(o.scen), o.agents, o.scen);
  if (o.agent < 0 || o.agent >= inst.size())
    throw CommandFailed("--agent " + std::to_string(o.agent) + " is not one of the " + std::to_string(inst.size()) + " agents", mapfw::ExitCode::Usage);
  std::vector<std::vector<mapfw::Action>> steps;
  if (!o.actions.empty()) steps = mapfw::app::read_joint_actions(o.actions, o.agents);
  if (!o.plan.empty()) steps = plan_actions(map.grid, inst, o.plan);
  const std::string& source = o.actions.empty() ? o.plan : o.actions;
  if (o.step < 0) throw CommandFailed("--step must be >= 0", mapfw::ExitCode::Usage);
  if (o.step > static_cast<int>(steps.size()) && !source.empty())
    throw CommandFailed("--step " + std::to_string(o.step) + " is beyond the " + std::to_string(steps.size()) +
                            " steps of " + source, mapfw::ExitCode::Usage);

  mapfw::Simulator sim(map.grid, inst, mapfw::SimConfig{mapfw::OnTarget::Nothing, std::max(o.step, 1)});
  tk::ObservationEncoder enc(map.grid);
  enc.reset(sim);
  // Without an action file every agent waits: the step only ages the histories.
  const std::vector<mapfw::Action> wait_all(inst.size(), mapfw::kWait);
  for (int t = 0; t < o.step; ++t) {
    sim.step(steps.empty() ? wait_all : steps[t]);
    enc.step(sim);
  }
  tk::Observation tokens;
  std::array<int, tk::kMaxAgents> slots;
  enc.encode(o.agent, tokens, slots);

  if (o.json) {
    nlohmann::json j;
    j["tokens"] = std::vector<int>(tokens.begin(), tokens.end());
    auto& agents = j["agents"] = nlohmann::json::array();
    for (int s : slots)
      if (s >= 0) agents.push_back(s);
    std::cout << j.dump() << "\n";
    return;
  }
  const mapfw::Cell pos = map.grid.cell(sim.positions()[o.agent]), goal = map.grid.cell(inst.goals[o.agent]);
  std::cout << "map " << map.name << "  step " << o.step << "  agent " << o.agent << " at (" << pos.row << ","
            << pos.col << ") goal (" << goal.row << "," << goal.col << ")\n";
  std::cout << "slots:";
  for (int k = 0; k < tk::kMaxAgents && slots[k] >= 0; ++k) std::cout << " " << static_cast<char>('A' + k) << "=" << slots[k];
  std::cout << "\n" << tk::render(tk::decode(tokens));
}

const bool registered = mapfw::app::register_command({"tokens", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("tokens", "Show one agent's 256-token observation at a step, decoded");
  cmd->add_option("--map", opts->map, "map file (.map, or maps.yaml with --map-name)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--map-name", opts->map_name, "map inside a maps.yaml (default: the first)");
  cmd->add_option("--scen", opts->scen, "MovingAI .scen file (first N rows); without it the instance is sampled by --seed")
      ->check(CLI::ExistingFile);
  cmd->add_option("--seed", opts->seed, "instance seed when there is no --scen");
  cmd->add_option("--agents", opts->agents, "number of agents N")->required()->check(mapfw::app::within(mapfw::app::kAgentsBound));
  cmd->add_option("--actions", opts->actions, "joint actions, one line per step (N digits or N integers 0-4)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--plan", opts->plan, "or: a plan file (lacam3 `solution=` or JSON paths) of the same instance")
      ->check(CLI::ExistingFile)
      ->excludes("--actions");
  cmd->add_option("--step", opts->step, "time step t of the observation (0 = start)");
  cmd->add_option("--agent", opts->agent, "agent index i");
  cmd->add_flag("--json", opts->json, "print {\"tokens\":[256 ids],\"agents\":[agents in the slots]}");
  cmd->callback([opts] { run(*opts); });
}, 50});

}  // namespace
