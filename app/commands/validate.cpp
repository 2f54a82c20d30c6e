// mapfw validate: check a plan file against a map and scenario.
#include <iostream>

#include "command_registry.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/plan.hpp"
#include "mapfw/core/scen_io.hpp"

namespace {

struct Options {
  std::string map, scen, plan;
  int agents = 0;
};

void run(const Options& o) {
  const mapfw::Grid grid = mapfw::read_movingai_map(o.map);
  const mapfw::Solution sol = mapfw::read_plan(grid, o.plan);
  const auto scen = mapfw::read_scen(o.scen);
  const int agents = o.agents > 0 ? o.agents : (sol.empty() ? 0 : static_cast<int>(sol.front().size()));
  const mapfw::Instance inst = mapfw::instance_from_scen(grid, scen, agents, o.scen);
  const auto violations = mapfw::validate_solution(grid, inst, sol);
  if (!violations.empty()) {
    for (const auto& v : violations) std::cerr << o.plan << ": " << v.message << "\n";
    throw mapfw::app::CommandFailed("plan is invalid (" + std::to_string(violations.size()) + " violation(s) shown)", mapfw::ExitCode::Failed);
  }
  const auto cost = mapfw::plan_cost(inst, sol);
  std::cout << "valid: " << agents << " agents, makespan " << cost.makespan << ", SoC " << cost.soc << ", sum-of-loss "
            << cost.sum_of_loss << "\n";
}

const bool registered = mapfw::app::register_command({"validate", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("validate", "Check a plan (lacam3 solution= format or JSON paths); exit 1 if invalid");
  cmd->add_option("--map", opts->map, "MovingAI .map file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--scen", opts->scen, "MovingAI .scen file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--plan", opts->plan, "plan file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--agents", opts->agents, "number of agents (default: as many as the plan has)");
  cmd->callback([opts] { run(*opts); });
}, 45});

}  // namespace
