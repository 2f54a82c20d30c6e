// mapfw eval: run step-wise solvers over a benchmark suite (built-in, our suite
// file, or a published pogema-toolbox config) or over generated / given maps, in
// the simulator; prints a success-rate table per family and can write every
// episode as a JSON line for `mapfw report`. The same evaluation runs in this
// process, through an embedded coordinator and N local worker processes
// (--workers N), or on a running coordinator (--coordinator HOST:PORT); the
// output is the same (eval_service.hpp).
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "precision_option.hpp"
#include "eval_service.hpp"
#include "model_check.hpp"
#include "mapfw/eval/runner.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/eval/suite.hpp"

namespace {

namespace ev = mapfw::eval;

struct Options {
  std::string family, maps, agents = "8,16,32", seeds = "0", solvers = "greedy", model;
  std::string suite, out, maps_dir, osm, print_suite;
  std::vector<std::string> sets;
  int count = 16, crop = 0;
  uint64_t seed = 0;
  int max_steps = 128;
  int threads = 0;
  std::string precision;
  int time_limit_ms = 1000;
  bool finish = false, json = false, list = false, list_suites = false;
  mapfw::app::EvalServiceOptions service;
  CLI::Option *agents_opt = nullptr, *seeds_opt = nullptr, *steps_opt = nullptr, *solver_opt = nullptr,
              *threads_opt = nullptr;
};

std::string known_solvers() {
  std::string known;
  for (const auto& s : ev::list_solvers()) known += (known.empty() ? "" : ", ") + s.name;
  return known;
}

ev::Suite suite_from_options(const Options& o) {
  if (o.suite.empty()) {  // --family / --maps: a one-family suite built from the flags
    ev::SuiteFamily fam;
    fam.maps = mapfw::app::load_or_generate_maps(o.maps, o.family, o.count, o.seed);
    fam.name = !o.family.empty() ? o.family : std::filesystem::path(o.maps).stem().string();
    ev::Suite s;
    s.families.push_back(std::move(fam));
    return s;
  }
  ev::SuiteOptions so;
  if (!o.maps_dir.empty()) so.vars["maps_dir"] = o.maps_dir;
  if (!o.osm.empty()) so.vars["osm"] = o.osm;
  for (const auto& kv : o.sets) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw mapfw::app::CommandFailed("--set: expected NAME=VALUE, got '" + kv + "'", 2);
    so.vars[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  if (!o.maps.empty()) so.map_files.push_back(o.maps);
  so.crop = o.crop;
  return ev::load_suite(o.suite, so);
}

// The solvers to run: --solver when given, else the suite's own list (those we have).
std::vector<std::string> choose_solvers(const Options& o, const ev::Suite& suite) {
  std::vector<std::string> names;
  if (o.solver_opt->count() > 0 || suite.solvers.empty()) {
    names = mapfw::app::split_list(o.solvers, "--solver");
    for (const auto& name : names)
      if (!ev::solver_exists(name))
        throw mapfw::app::CommandFailed("--solver: unknown solver '" + name + "' (known: " + known_solvers() + ")", 2);
    return names;
  }
  std::string missing;
  for (const auto& name : suite.solvers) {
    if (ev::solver_exists(name)) names.push_back(name);
    else missing += (missing.empty() ? "" : ", ") + name;
  }
  if (names.empty())
    throw mapfw::app::CommandFailed("none of the suite's solvers (" + missing + ") is available; give --solver (known: " +
                                        known_solvers() + ")", 2);
  if (!missing.empty()) std::cerr << "note: the suite also names " << missing << ", which this build lacks\n";
  return names;
}

void apply_overrides(const Options& o, ev::Suite& suite) {
  for (auto& fam : suite.families) {
    if (o.suite.empty() || o.agents_opt->count() > 0) fam.agents = mapfw::app::parse_int_list(o.agents, "--agents");
    if (o.suite.empty() || o.seeds_opt->count() > 0) {
      fam.seeds.clear();
      for (int s : mapfw::app::parse_int_list(o.seeds, "--seeds")) fam.seeds.push_back(static_cast<uint64_t>(s));
    }
    if (o.suite.empty() || o.steps_opt->count() > 0) fam.sim.max_steps = o.max_steps;
    if (o.finish) fam.sim.on_target = mapfw::OnTarget::Finish;
  }
}

void run(const Options& o) {
  if (o.list) {
    for (const auto& s : ev::list_solvers()) std::cout << s.name << "\t" << s.description << "\n";
    return;
  }
  if (o.list_suites) {
    for (const auto& s : ev::builtin_suites()) std::cout << s.name << "\t" << s.description << "\n";
    return;
  }
  if (!o.print_suite.empty()) {
    try {
      std::cout << ev::builtin_suite_text(o.print_suite);
    } catch (const std::invalid_argument& e) {
      throw mapfw::app::CommandFailed(std::string("--print-suite: ") + e.what(), 2);
    }
    return;
  }
  ev::Suite suite;
  try {
    suite = suite_from_options(o);
  } catch (const mapfw::InputError& e) {
    throw mapfw::app::CommandFailed(e.what(), 2);
  }
  for (const auto& note : suite.notes) std::cerr << "note: " << note << "\n";
  apply_overrides(o, suite);
  const std::vector<std::string> solvers = choose_solvers(o, suite);
  // A solver that cannot run the model (e.g. Slow on a model without a world head)
  // is refused before any episode runs, here and through the service alike.
  if (!o.model.empty()) mapfw::app::check_model_for_solvers(o.model, solvers);

  std::ofstream out;
  if (!o.out.empty()) {
    out.open(o.out, std::ios::trunc);
    if (!out) throw mapfw::app::CommandFailed("--out: cannot write '" + o.out + "'");
  }
  // Every family's records in the in-process order, whichever way they ran.
  auto report_family = [&](const ev::SuiteFamily& fam, const std::vector<ev::SuiteRecord>& records) {
    std::vector<ev::EpisodeRecord> family_records;
    for (const auto& r : records) {
      if (out.is_open()) out << ev::suite_record_json(r) << "\n";
      if (o.json) std::cout << ev::episode_json(r.episode) << "\n";
      family_records.push_back(r.episode);
    }
    out.flush();
    std::cout << "\n" << fam.name << ": " << fam.maps.size() << " map(s) x " << fam.seeds.size() << " seed(s), horizon "
              << fam.sim.max_steps << "\n"
              << ev::format_table(ev::aggregate(family_records));
    return family_records.size();
  };

  const auto t0 = std::chrono::steady_clock::now();
  size_t episodes = 0;
  if (o.service.enabled()) {
    // A job's spec does not carry a precision yet: its workers would run fp32 under a bf16 or int8 label.
    if (mapfw::model::parse_precision(o.precision) != mapfw::model::kDefaultPrecision)
      throw mapfw::app::CommandFailed("--precision " + o.precision + ": only in-process evaluations run other than fp32 "
                                      "(not with --workers or --coordinator)", 2);
    mapfw::app::EvalServiceOptions service = o.service;
    service.model = o.model;
    service.time_limit_ms = o.time_limit_ms;
    service.worker_threads = o.threads_opt->count() > 0 ? o.threads : 1;
    const auto run = mapfw::app::run_eval_through_service(suite, solvers, service);
    for (size_t f = 0; f < suite.families.size(); ++f) episodes += report_family(suite.families[f], run.families[f]);
    if (!run.where.empty()) std::cout << "\nresults stored in " << run.where << "\n";
    run.throw_if_failed();
  } else {
    ev::EvalConfig base;
    base.options.time_limit_ms = o.time_limit_ms;
    base.options.model_path = o.model;
    base.options.precision = mapfw::app::precision_of(o.precision);
    base.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    for (const auto& fam : suite.families) {
      std::vector<ev::SuiteRecord> family_records;
      for (const auto& name : solvers) {
        base.solver = name;
        mapfw::app::ProgressLine progress(fam.name + " " + name);
        auto records = ev::run_suite_family(suite, fam, base, [&](size_t done, size_t total) { progress.update(done, total); });
        progress.finish();
        family_records.insert(family_records.end(), records.begin(), records.end());
      }
      episodes += report_family(fam, family_records);
    }
  }
  if (out.is_open() && !out) throw mapfw::app::CommandFailed("--out: writing '" + o.out + "' failed");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "\n" << episodes << " episode(s) in " << seconds << " s" << (o.out.empty() ? "" : ", written to " + o.out) << "\n";
}

const bool registered = mapfw::app::register_command({"eval", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("eval", "Evaluate step-wise solvers on a suite or on maps; prints CSR/ISR/SoC/makespan tables");
  cmd->add_option("--suite", opts->suite, "built-in suite (see --list-suites) or suite / pogema-toolbox config file");
  cmd->add_option("--out", opts->out, "write one JSON line per episode to this file (input of `mapfw report`)");
  cmd->add_option("--maps-dir", opts->maps_dir, "folder of .map files for suites that use ${maps_dir} (movingai)");
  cmd->add_option("--osm", opts->osm, "OSM extract for suites that use ${osm} (europe)");
  cmd->add_option("--set", opts->sets, "NAME=VALUE for ${NAME} in a suite file (repeatable)");
  cmd->add_option("--crop", opts->crop, "with a pogema config: cut --maps / --maps-dir maps into NxN tiles first");
  cmd->add_option("--family", opts->family, "without --suite: generate maps of this family (random, mazes, warehouse, puzzles, empty)");
  cmd->add_option("--maps", opts->maps, "without --suite: a .map or maps.yaml file; with a pogema config: where its maps are");
  cmd->add_option("--count", opts->count, "number of maps (generated, or first K of --maps)");
  cmd->add_option("--seed", opts->seed, "first map seed of --family");
  opts->agents_opt = cmd->add_option("--agents", opts->agents, "agent counts, e.g. 8,16,32 (overrides the suite's)");
  opts->seeds_opt = cmd->add_option("--seeds", opts->seeds, "instance seeds, e.g. 0 or 0-9 (overrides the suite's)");
  opts->steps_opt = cmd->add_option("--max-steps", opts->max_steps, "episode horizon (overrides the suite's)")->check(CLI::PositiveNumber);
  opts->solver_opt = cmd->add_option("--solver", opts->solvers, "solver name(s), comma separated (see --list-solvers)");
  cmd->add_option("--model", opts->model, "weight file for MAPF-World solvers");
  mapfw::app::add_precision_option(cmd, opts->precision);
  cmd->add_option("--time-limit-ms", opts->time_limit_ms, "planning budget for centralised solvers");
  opts->threads_opt = cmd->add_option("--threads", opts->threads,
                                      "threads (default: all cores; with --workers: shards each worker runs at once, default 1)");
  mapfw::app::add_eval_service_options(cmd, opts->service);
  cmd->add_flag("--finish", opts->finish, "on_target=finish (agents leave at their goal)");
  cmd->add_flag("--json", opts->json, "also print one JSON line per episode");
  cmd->add_flag("--list-solvers", opts->list, "list the solver names and exit");
  cmd->add_flag("--list-suites", opts->list_suites, "list the built-in suites and exit");
  cmd->add_option("--print-suite", opts->print_suite, "print the YAML of a built-in suite and exit");
  cmd->callback([opts] { run(*opts); });
}, 30});

}  // namespace
