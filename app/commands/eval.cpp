// mapfw eval: run step-wise solvers over generated or given maps in the
// simulator and print a success-rate table per agent count.
#include <iostream>
#include <thread>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/eval/runner.hpp"

namespace {

struct Options {
  std::string family, maps, agents = "8,16,32", seeds = "0", solvers = "greedy", model;
  int count = 16;
  uint64_t seed = 0;
  int max_steps = 128;
  int threads = 0;
  int time_limit_ms = 1000;
  bool finish = false, json = false, list = false;
};

void run(const Options& o) {
  namespace ev = mapfw::eval;
  if (o.list) {
    for (const auto& s : ev::list_solvers()) std::cout << s.name << "\t" << s.description << "\n";
    return;
  }
  ev::EvalConfig cfg;
  cfg.maps = mapfw::app::load_or_generate_maps(o.maps, o.family, o.count, o.seed);
  cfg.agents = mapfw::app::parse_int_list(o.agents, "--agents");
  for (int s : mapfw::app::parse_int_list(o.seeds, "--seeds")) cfg.seeds.push_back(static_cast<uint64_t>(s));
  cfg.seeds.erase(cfg.seeds.begin());  // drop the default {0}
  cfg.sim.max_steps = o.max_steps;
  cfg.sim.on_target = o.finish ? mapfw::OnTarget::Finish : mapfw::OnTarget::Nothing;
  cfg.options.time_limit_ms = o.time_limit_ms;
  cfg.options.model_path = o.model;
  cfg.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<ev::EpisodeRecord> all;
  size_t solver_start = 0;
  std::string list = o.solvers;
  std::vector<std::string> names;
  while (solver_start <= list.size()) {
    const size_t comma = list.find(',', solver_start);
    names.push_back(list.substr(solver_start, comma == std::string::npos ? std::string::npos : comma - solver_start));
    if (comma == std::string::npos) break;
    solver_start = comma + 1;
  }
  for (const auto& name : names)
    if (!ev::solver_exists(name)) {
      std::string known;
      for (const auto& s : ev::list_solvers()) known += (known.empty() ? "" : ", ") + s.name;
      throw mapfw::app::CommandFailed("--solver: unknown solver '" + name + "' (known: " + known + ")", 2);
    }
  for (const auto& name : names) {
    cfg.solver = name;
    mapfw::app::ProgressLine progress("eval " + name);
    auto records = ev::run_eval(cfg, [&](size_t done, size_t total) { progress.update(done, total); });
    progress.finish();
    if (o.json)
      for (const auto& r : records) std::cout << ev::episode_json(r) << "\n";
    all.insert(all.end(), records.begin(), records.end());
  }
  std::cout << "\n" << cfg.maps.size() << " map(s) x " << cfg.seeds.size() << " seed(s), horizon " << cfg.sim.max_steps << "\n";
  std::cout << ev::format_table(ev::aggregate(all));
}

const bool registered = mapfw::app::register_command({"eval", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("eval", "Evaluate step-wise solvers in the simulator; prints CSR/ISR/SoC/makespan tables");
  cmd->add_option("--family", opts->family, "generate maps of this family (random, mazes, warehouse, puzzles, empty)");
  cmd->add_option("--maps", opts->maps, "use the maps of a .map or maps.yaml file instead");
  cmd->add_option("--count", opts->count, "number of maps (generated, or first K of --maps)");
  cmd->add_option("--seed", opts->seed, "first map seed of --family");
  cmd->add_option("--agents", opts->agents, "agent counts, e.g. 8,16,32");
  cmd->add_option("--seeds", opts->seeds, "instance seeds, e.g. 0 or 0-9");
  cmd->add_option("--max-steps", opts->max_steps, "episode horizon")->check(CLI::PositiveNumber);
  cmd->add_option("--solver", opts->solvers, "solver name(s), comma separated (see --list-solvers)");
  cmd->add_option("--model", opts->model, "weight file for MAPF-World solvers");
  cmd->add_option("--time-limit-ms", opts->time_limit_ms, "planning budget for centralised solvers");
  cmd->add_option("--threads", opts->threads, "worker threads (default: all cores)");
  cmd->add_flag("--finish", opts->finish, "on_target=finish (agents leave at their goal)");
  cmd->add_flag("--json", opts->json, "also print one JSON line per episode");
  cmd->add_flag("--list-solvers", opts->list, "list the solver names and exit");
  cmd->callback([opts] { run(*opts); });
}, 30});

}  // namespace
