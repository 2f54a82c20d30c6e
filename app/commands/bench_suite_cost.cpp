// mapfw bench suite-cost: what evaluating a MAPF-World model on a whole suite costs, from a
// sample of its episodes (docs/model.md, "Precision"). Per family and agent count it runs a few
// episodes end to end (tokens, forward passes, simulator) on one thread, measures decisions
// (agents x steps) per CPU second, and projects the CPU-hours of every episode of the suite
// (each agent count's episodes at its sampled CPU seconds per episode).
//   mapfw bench suite-cost --model M.mfw --suite ../shared/data/configs/mapf-gpt-eval/01-random/01-random.yaml \
//       [--solver mapfw-fast] [--precision bf16] [--sample 4]
#include <sys/resource.h>

#include <cstdio>
#include <iostream>
#include <map>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/eval/runner.hpp"
#include "mapfw/eval/suite.hpp"
#include "model_check.hpp"
#include "precision_option.hpp"

namespace {

namespace ev = mapfw::eval;

struct Options {
  std::string model, suite, maps, maps_dir, solver = "mapfw-fast", precision;
  int sample = 4, crop = 0;
};

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void run(const Options& o) {
  mapfw::app::check_model_for_solvers(o.model, {o.solver});
  ev::SuiteOptions so;
  if (!o.maps_dir.empty()) so.vars["maps_dir"] = o.maps_dir;
  if (!o.maps.empty()) so.map_files.push_back(o.maps);
  so.crop = o.crop;
  ev::Suite suite;
  try {
    suite = ev::load_suite(o.suite, so);
  } catch (const mapfw::InputError& e) {
    throw mapfw::app::CommandFailed(e.what(), mapfw::ExitCode::Usage);
  }
  const mapfw::model::Precision precision = mapfw::app::precision_of(o.precision);
  std::printf("%-12s %7s %9s %9s %14s %12s\n", "family", "agents", "episodes", "sampled", "decisions/cpu-s", "cpu-hours");
  double total_hours = 0, total_decisions = 0, total_cpu = 0;
  for (const ev::SuiteFamily& fam : suite.families) {
    ev::EvalConfig config;
    config.maps = fam.maps;
    config.sim = fam.sim;
    config.solver = o.solver;
    config.options.model_path = o.model;
    config.options.precision = precision;
    config.threads = 1;
    for (int agents : fam.agents) {
      // Spread over the maps and seeds: every k-th (map, seed) pair of this agent count.
      const size_t pairs = fam.maps.size() * fam.seeds.size();
      const size_t n = std::min<size_t>(static_cast<size_t>(o.sample), pairs), stride = pairs / n;
      std::vector<ev::EpisodeTask> tasks;
      for (size_t k = 0; k < n; ++k) {
        const size_t p = k * stride;
        tasks.push_back({static_cast<int>(p / fam.seeds.size()), agents, fam.seeds[p % fam.seeds.size()]});
      }
      const double cpu0 = cpu_seconds();
      const auto records = ev::run_tasks(config, tasks);
      const double cpu = cpu_seconds() - cpu0;
      double decisions = 0;
      for (const auto& r : records) {
        if (!r.error.empty()) throw mapfw::app::CommandFailed(fam.name + ": " + r.error);
        decisions += static_cast<double>(r.agents) * r.metrics.steps;
      }
      const double hours = cpu / static_cast<double>(n) * static_cast<double>(pairs) / 3600.0;
      total_hours += hours;
      total_decisions += decisions;
      total_cpu += cpu;
      std::printf("%-12s %7d %9zu %9zu %14.1f %12.3f\n", fam.name.c_str(), agents, pairs, n, decisions / cpu, hours);
      std::fflush(stdout);
    }
  }
  std::printf("suite %s, solver %s, precision %s: %.1f decisions per CPU second over the sample, "
              "projected %.2f CPU-hours for the whole suite\n",
              suite.name.c_str(), o.solver.c_str(), o.precision.c_str(), total_decisions / total_cpu, total_hours);
}

const bool registered = mapfw::app::register_command({"bench-suite-cost", [](CLI::App& root) {
  CLI::App* bench = &mapfw::app::command_group(root, "bench", "Benchmarks (`mapfw bench <what> --help`)");
  auto o = std::make_shared<Options>();
  auto* cmd = bench->add_subcommand("suite-cost", "Project the CPU-hours of evaluating a model on a whole suite from a sample of its episodes");
  cmd->add_option("--model", o->model, "weight file of the MAPF-World model")->required();
  cmd->add_option("--suite", o->suite, "built-in suite or suite / pogema-toolbox config file")->required();
  cmd->add_option("--solver", o->solver, "a MAPF-World solver (see mapfw eval --list-solvers)")->capture_default_str();
  mapfw::app::add_precision_option(cmd, o->precision);
  cmd->add_option("--sample", o->sample, "episodes run per family and agent count")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--maps", o->maps, "maps.yaml / .map files for a pogema config without sibling maps");
  cmd->add_option("--maps-dir", o->maps_dir, "folder of .map files for suites that use ${maps_dir}");
  cmd->add_option("--crop", o->crop, "with a pogema config: cut the maps into NxN tiles first");
  cmd->callback([o] { run(*o); });
}, 90});

}  // namespace
