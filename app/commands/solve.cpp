// mapfw solve: run LaCAM* or PIBT on one instance; JSON summary, lacam3-style plan file.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "solve_common.hpp"

namespace {

struct Options {
  mapfw::app::ProblemSource problem;
  std::string solver = "lacam", out, objective = "soc", save_scen;
  int time_limit_ms = 1000;
  int threads = 1, samples = 0;
  long max_iterations = 0;
  uint64_t seed = 0;
  bool json = false, first_only = false, cpu_clock = false, stats = false;
};

void run(const Options& o) {
  using namespace mapfw;
  app::ProblemSource src = o.problem;
  src.seed = o.seed;
  const app::Problem p = app::load_problem(src);
  if (!o.save_scen.empty()) write_scen(instance_to_scen(p.map.grid, p.inst, p.map_label), o.save_scen);
  solvers::SolveOptions opt;
  opt.time_limit_ms = o.time_limit_ms;
  opt.seed = o.seed;
  opt.threads = o.threads;
  opt.pibt_samples = o.samples;
  opt.anytime = !o.first_only;
  opt.max_iterations = o.max_iterations;
  opt.cpu_clock = o.cpu_clock;
  opt.objective = app::parse_objective(o.objective);
  // The anytime search's progress on a terminal, as lacam3's -v: the first solution, then each
  // improvement with the lower bound and the time. Quiet in a pipe or a log, and with --json.
  if (!o.json && isatty(STDERR_FILENO)) {
    opt.on_improvement = [first = true, objective = o.objective](long value, double at_ms, long lower_bound) mutable {
      const double gap = lower_bound > 0 ? 100.0 * static_cast<double>(value - lower_bound) / static_cast<double>(lower_bound) : 0.0;
      std::fprintf(stderr, "%s %s %ld (lower bound %ld, +%.1f%%) at %.0f ms\n", first ? "first solution:" : "improved:",
                   objective == "soc" ? "SoC" : "sum-of-loss", value, lower_bound, gap, at_ms);
      first = false;
    };
  }
  if (!o.json) {
    std::cerr << "solving " << p.inst.size() << " agents on " << p.map_label << " (" << p.map.grid.rows() << "x"
              << p.map.grid.cols() << ") with " << o.solver << ", " << o.time_limit_ms << " ms...\n";
  }
  solvers::SolveResult r;
  try {
    r = solvers::solve(o.solver, p.map.grid, p.inst, opt);
  } catch (const std::invalid_argument& e) {
    throw InputError("--solver", 0, e.what());
  }
  if (!o.out.empty() && r.solved()) {
    std::ofstream file(o.out);
    if (!file) throw app::CommandFailed("cannot write " + o.out);
    PlanFileHeader header;
    header.fields = {{"agents", std::to_string(p.inst.size())},
                     {"map_file", p.map_label},
                     {"solver", o.solver == "lacam" ? "mapfw-lacam*" : "mapfw-pibt"},
                     {"solved", "1"},
                     {"soc", std::to_string(r.cost.soc)},
                     {"soc_lb", std::to_string(r.soc_lb)},
                     {"makespan", std::to_string(r.cost.makespan)},
                     {"makespan_lb", std::to_string(r.makespan_lb)},
                     {"sum_of_loss", std::to_string(r.cost.sum_of_loss)},
                     {"sum_of_loss_lb", std::to_string(r.soc_lb)},
                     {"comp_time", std::to_string(static_cast<long>(r.time_total_ms))},
                     {"seed", std::to_string(o.seed)}};
    write_lacam_plan(p.map.grid, r.solution, file, header);
    if (!file) throw app::CommandFailed("error while writing " + o.out);
  }
  if (o.json) {
    nlohmann::json j = app::result_json(r);
    if (o.stats) j["stats"] = app::stats_json(r.stats);
    std::cout << j.dump() << "\n";
  } else if (o.stats) {
    app::print_stats(std::cerr, r.stats);
  }
  if (!o.json && r.solved()) {
    std::cout << "solved" << (!r.optimal ? "" : r.cost.soc == r.soc_lb ? " (optimal: SoC equals the lower bound)" : " (optimal for sum-of-loss)") << ": SoC " << r.cost.soc << " (LB "
              << r.soc_lb << "), makespan " << r.cost.makespan << " (LB " << r.makespan_lb << "), sum-of-loss "
              << r.cost.sum_of_loss << "; first solution " << r.time_first_ms << " ms, total " << r.time_total_ms
              << " ms, " << r.iterations << " iterations" << (o.out.empty() ? "" : "; plan in " + o.out) << "\n";
  }
  if (!r.solved()) {
    throw app::CommandFailed(r.status == "no solution"
                                 ? std::string("no solution") + (o.solver == "lacam" ? " (search space exhausted)" : " (PIBT step limit reached)")
                                 : "no solution within " + std::to_string(static_cast<long>(o.time_limit_ms)) + " ms (timeout)");
  }
}

const bool registered = mapfw::app::register_command({"solve", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("solve", "Solve one MAPF instance with LaCAM* or PIBT; exit 1 without a solution");
  mapfw::app::add_problem_options(cmd, opts->problem);
  cmd->add_option("--solver", opts->solver, "lacam (anytime, complete) or pibt")->check(CLI::IsMember({"lacam", "pibt"}));
  cmd->add_option("--time-limit-ms", opts->time_limit_ms, "budget for the whole call, distance tables included");
  cmd->add_option("--threads", opts->threads, "LaCAM* search threads (they share their best plans)");
  cmd->add_option("--seed", opts->seed, "seed of the solver, of the sampled instance and (without --map-seed) of a generated map");
  cmd->add_option("--objective", opts->objective, "soc (default) or sum-of-loss");
  cmd->add_option("--samples", opts->samples, "LaCAM*: PIBT samples per successor (0 = automatic)");
  cmd->add_flag("--first-only", opts->first_only, "LaCAM*: stop at the first solution");
  cmd->add_option("--max-iterations", opts->max_iterations,
                  "LaCAM*: also stop after this many search iterations per thread (0 = no limit; with one thread the "
                  "same plan on every machine)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--cpu-clock", opts->cpu_clock,
                "benchmarks on a shared machine: budget and times in process CPU time / threads, not wall time");
  cmd->add_option("--out", opts->out, "write the plan (lacam3 `solution=` format)");
  cmd->add_option("--save-scen", opts->save_scen, "write the instance as a MovingAI .scen file (e.g. a sampled one)");
  cmd->add_flag("--json", opts->json, "print one JSON object");
  cmd->add_flag("--stats", opts->stats,
                "LaCAM*: the search statistics per worker and how the best plan improved (on stderr; with --json, "
                "in its \"stats\" key)");
  cmd->callback([opts] { run(*opts); });
}, 20});

}  // namespace
