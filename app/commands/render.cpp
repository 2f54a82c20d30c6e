// mapfw render: one episode as an animated SVG or HTML page (agents, goals,
// paths so far), from a map, an optional scenario and a solver; for MAPF-World
// Slow and Thinking also the world model's predicted next positions.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "precision_option.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/scen_io.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/report/episode_svg.hpp"
#include "mapfw/report/world_prediction.hpp"

namespace {

struct Options {
  std::string map, map_name, scen, solver = "greedy", out, model, precision;
  int agents = 16, max_steps = 128, time_limit_ms = 1000, threads = 1;
  uint64_t seed = 0;
  double seconds_per_step = 0.2;
  bool no_trails = false;
};

void run(const Options& o) {
  namespace rp = mapfw::report;
  const std::string ext = std::filesystem::path(o.out).extension().string();
  if (ext != ".svg" && ext != ".html") throw mapfw::app::CommandFailed("--out: expected a .svg or .html file name", mapfw::ExitCode::Usage);
  if (!mapfw::eval::solver_exists(o.solver)) throw mapfw::app::CommandFailed("--solver: unknown solver '" + o.solver + "'", mapfw::ExitCode::Usage);
  mapfw::MapSpec map;
  mapfw::Instance instance;
  try {
    map = mapfw::app::pick_map(o.map, "--map", o.map_name);
    instance = o.scen.empty() ? mapfw::make_instance(map, o.agents, o.seed)
                              : mapfw::instance_from_scen(map.grid, mapfw::read_scen(o.scen), o.agents, o.scen);
    mapfw::check_instance(map.grid, instance, o.scen.empty() ? o.map : o.scen);
  } catch (const mapfw::InputError& e) {
    throw mapfw::app::CommandFailed(e.what(), mapfw::ExitCode::Usage);
  } catch (const std::invalid_argument& e) {
    throw mapfw::app::CommandFailed(std::string("cannot place the agents: ") + e.what(), mapfw::ExitCode::Usage);
  }
  mapfw::eval::SolverOptions so;
  so.time_limit_ms = o.time_limit_ms;
  so.model_path = o.model;
  so.precision = mapfw::app::precision_of(o.precision);
  so.threads = o.threads;
  auto policy = mapfw::eval::make_solver(o.solver, so);
  mapfw::SimConfig sim;
  sim.max_steps = o.max_steps;
  std::cerr << "render: running " << o.solver << " with " << instance.size() << " agents on " << map.name << "\n";
  // Slow and Thinking run the world head: show what it predicts (report/world_prediction.hpp).
  const auto probe = rp::make_world_prediction_probe(*policy);
  std::vector<rp::StepProbe*> probes;
  if (probe) probes.push_back(probe.get());
  const auto progress = [&](int t) {
    if (t % 16 == 0 || t == o.max_steps) std::cerr << "\rrender: step " << t << " / " << o.max_steps << std::flush;
  };
  rp::EpisodeTrace trace = rp::record_episode(map.grid, instance, sim, *policy, o.seed, probes, progress);
  std::cerr << "\n";
  trace.map_name = map.name;
  trace.solver = o.solver;
  rp::EpisodeSvgOptions options;
  options.seconds_per_step = o.seconds_per_step;
  options.trails = !o.no_trails;
  const std::string text = ext == ".svg" ? rp::render_episode_svg(trace, options) : rp::render_episode_html(trace, options);
  std::ofstream out(o.out, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw mapfw::app::CommandFailed("--out: cannot write '" + o.out + "'");
  std::cout << o.solver << " on " << map.name << ": " << instance.size() << " agents, " << trace.steps() << " steps, CSR "
            << trace.metrics.csr << ", ISR " << trace.metrics.isr << ", SoC " << trace.metrics.soc << ", makespan "
            << trace.metrics.makespan << "\n";
  for (const auto& overlay : trace.overlays) {
    const rp::PredictionScore score = rp::score_overlay(trace, overlay);
    std::cout << overlay.label << ": " << score.correct << " of " << score.predictions << " correct (accuracy "
              << score.fraction() << ")\n";
  }
  std::cout << "wrote " << o.out << " (" << text.size() / 1024 << " KiB)\n";
}

const bool registered = mapfw::app::register_command({"render", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("render", "Animate one episode as SVG (SMIL) or HTML (with a step slider)");
  cmd->add_option("--map", opts->map, ".map or maps.yaml file")->required();
  cmd->add_option("--map-name", opts->map_name, "map inside a maps.yaml (default: the first)");
  cmd->add_option("--scen", opts->scen, "MovingAI .scen file (default: agents placed by --seed)");
  cmd->add_option("--agents", opts->agents, "number of agents")->check(mapfw::app::within(mapfw::app::kAgentsBound));
  cmd->add_option("--seed", opts->seed, "instance seed (without --scen) and solver seed");
  cmd->add_option("--solver", opts->solver, "solver name (see `mapfw eval --list-solvers`)");
  cmd->add_option("--model", opts->model, "weight file for MAPF-World solvers");
  mapfw::app::add_precision_option(cmd, opts->precision);
  cmd->add_option("--threads", opts->threads, "threads of the MAPF-World inference engine")->check(mapfw::app::positive_number());
  cmd->add_option("--time-limit-ms", opts->time_limit_ms, "planning budget for centralised solvers");
  cmd->add_option("--max-steps", opts->max_steps, "episode horizon")->check(mapfw::app::within(mapfw::app::kHorizonBound));
  cmd->add_option("--seconds-per-step", opts->seconds_per_step, "animation speed")->check(mapfw::app::positive_number());
  cmd->add_flag("--no-trails", opts->no_trails, "leave out the paths so far (smaller file)");
  cmd->add_option("--out", opts->out, "episode.svg or episode.html")->required();
  cmd->callback([opts] { run(*opts); });
}, 36});

}  // namespace
