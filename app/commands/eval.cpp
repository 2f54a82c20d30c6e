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
#include <memory>
#include <thread>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "eval_out.hpp"
#include "precision_option.hpp"
#include "eval_service.hpp"
#include "interrupt.hpp"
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
  bool finish = false, json = false, list = false, list_suites = false, resume = false, force = false;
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
    if (eq == std::string::npos || eq == 0) throw mapfw::app::CommandFailed("--set: expected NAME=VALUE, got '" + kv + "'", mapfw::ExitCode::Usage);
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
        throw mapfw::app::CommandFailed("--solver: unknown solver '" + name + "' (known: " + known_solvers() + ")", mapfw::ExitCode::Usage);
    return names;
  }
  std::string missing;
  for (const auto& name : suite.solvers) {
    if (ev::solver_exists(name)) names.push_back(name);
    else missing += (missing.empty() ? "" : ", ") + name;
  }
  if (names.empty())
    throw mapfw::app::CommandFailed("none of the suite's solvers (" + missing + ") is available; give --solver (known: " +
                                        known_solvers() + ")", mapfw::ExitCode::Usage);
  if (!missing.empty()) std::cerr << "note: the suite also names " << missing << ", which this build lacks\n";
  return names;
}

void apply_overrides(const Options& o, ev::Suite& suite) {
  for (auto& fam : suite.families) {
    if (o.suite.empty() || o.agents_opt->count() > 0) fam.agents = mapfw::app::parse_int_list(o.agents, "--agents", mapfw::app::kAgentsBound);
    if (o.suite.empty() || o.seeds_opt->count() > 0) {
      fam.seeds.clear();
      for (int s : mapfw::app::parse_int_list(o.seeds, "--seeds", mapfw::app::kSeedBound)) fam.seeds.push_back(static_cast<uint64_t>(s));
    }
    if (o.suite.empty() || o.steps_opt->count() > 0) fam.sim.max_steps = o.max_steps;
    if (o.finish) fam.sim.on_target = mapfw::OnTarget::Finish;
  }
}

// The identity fields of one episode of this run (what --resume matches the file's lines by).
ev::SuiteRecord episode_of(const ev::Suite& suite, const ev::SuiteFamily& fam, const std::string& solver,
                           const std::string& model_hash, const ev::EpisodeTask& t) {
  ev::SuiteRecord r{suite.name, fam.name, {}};
  r.episode.solver = solver;
  r.episode.model_hash = model_hash;
  r.episode.map_name = fam.maps.at(static_cast<size_t>(t.map_index)).name;
  r.episode.map_hash = fam.maps.at(static_cast<size_t>(t.map_index)).grid.hash();
  r.episode.agents = t.agents;
  r.episode.seed = t.seed;
  r.episode.max_steps = fam.sim.max_steps;
  return r;
}

// Every episode this run makes, identity fields only (for checking a file to resume).
std::vector<ev::SuiteRecord> run_episodes(const ev::Suite& suite, const std::vector<std::string>& solvers,
                                          const std::string& model, const std::string& precision) {
  std::vector<ev::SuiteRecord> all;
  ev::ModelCache models;
  ev::SolverOptions options;
  options.model_path = model;
  options.precision = mapfw::app::precision_of(precision);  // the name recorded is the run's
  for (const auto& name : solvers) {
    const std::string solver = ev::canonical_solver_name(name), model_hash = ev::solver_model_hash(name, options, models);
    for (const auto& fam : suite.families) {
      ev::EvalConfig cfg;
      cfg.maps = fam.maps;
      cfg.agents = fam.agents;
      cfg.seeds = fam.seeds;
      for (const auto& t : ev::expand_tasks(cfg)) all.push_back(episode_of(suite, fam, solver, model_hash, t));
    }
  }
  return all;
}

void run(const Options& o) {
  if (o.list) {
    for (const auto& s : ev::list_solvers()) std::cout << s.name << "\t" << s.description << "\n";
    // The names above are the bases; model/policy_spec.hpp parses the rest.
    std::cout << "\nMAPF-World solvers (with --model) are named MODE[H][+sample][+shield]:\n"
                 "  mapfw-fast           the fast head on the real observation, every step\n"
                 "  mapfw-slowH          Slow(H): H steps on the world head's predicted neighbours, then one fast step\n"
                 "  mapfw-thinkH         Thinking(H): one real step, then H-1 on the model's own predictions\n"
                 "  +sample              seeded sampling instead of argmax\n"
                 "  +shield              collision shield: the action logits as each agent's preferences in a PIBT step\n"
                 "  other spellings: fast, slow, slow:3, thinking:2, think2, fast+argmax (e.g. slow:2+sample+shield)\n"
                 "Through `mapfw submit`, NAME:key=value[,key=value] gives a solver parameters (e.g. lacam:time_limit_ms=500,\n"
                 "folded into the job's --time-limit-ms).\n";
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
      throw mapfw::app::CommandFailed(std::string("--print-suite: ") + e.what(), mapfw::ExitCode::Usage);
    }
    return;
  }
  ev::Suite suite;
  try {
    suite = suite_from_options(o);
  } catch (const mapfw::InputError& e) {
    throw mapfw::app::CommandFailed(e.what(), mapfw::ExitCode::Usage);
  }
  for (const auto& note : suite.notes) std::cerr << "note: " << note << "\n";
  apply_overrides(o, suite);
  const std::vector<std::string> solvers = choose_solvers(o, suite);
  // A solver that cannot run the model (e.g. Slow on a model without a world head)
  // is refused before any episode runs, here and through the service alike.
  if (!o.model.empty()) mapfw::app::check_model_for_solvers(o.model, solvers);
  for (const auto& name : solvers)
    if (o.model.empty() && ev::solver_is_model(name))
      throw mapfw::app::CommandFailed("--solver " + name + " needs a MAPF-World weight file: give --model FILE", mapfw::ExitCode::Usage);

  std::unique_ptr<mapfw::app::EpisodeFile> out;
  if (!o.out.empty()) {
    using Mode = mapfw::app::EpisodeFile::Mode;
    out = std::make_unique<mapfw::app::EpisodeFile>(o.out, o.resume ? Mode::Resume : o.force ? Mode::Force : Mode::Create);
    if (o.resume) {
      out->check_belongs_to(run_episodes(suite, solvers, o.model, o.precision));
      if (!out->earlier().empty())
        std::cerr << "resume: " << out->earlier().size() << " episode(s) already in " << o.out << " are not run again\n";
    }
  }
  // Ctrl-C stops at the next batch; every finished episode is in --out by then.
  mapfw::app::Interrupt::arm();
  auto interrupted = [&](size_t kept) {
    std::string how = o.out.empty() ? "" : "; " + std::to_string(out->appended()) + " episode(s) of this run are in " + o.out +
                                                 ": run the same command with --resume to finish the rest";
    return mapfw::app::CommandFailed("interrupted after " + std::to_string(kept) + " episode(s)" + how,
                                     mapfw::signal_exit(mapfw::app::Interrupt::signal()));
  };
  // An episode ends: its line goes to --out at once (and to stdout with --json).
  auto keep = [&](const ev::SuiteRecord& r) {
    if (out && !out->holds(mapfw::app::episode_identity(r))) out->append(r);
    if (o.json) std::cout << ev::episode_json(r.episode) << "\n" << std::flush;
  };
  // A family's table: this run's episodes and, on a resume, those the file already held.
  auto report_family = [&](const ev::SuiteFamily& fam, const std::vector<ev::SuiteRecord>& records) {
    std::vector<ev::EpisodeRecord> family_records;
    if (out)
      for (const auto& r : out->earlier())
        if (r.family == fam.name) family_records.push_back(r.episode);
    for (const auto& r : records) family_records.push_back(r.episode);
    std::cout << "\n" << fam.name << ": " << fam.maps.size() << " map(s) x " << fam.seeds.size() << " seed(s), horizon "
              << fam.sim.max_steps << "\n"
              << ev::format_table(ev::aggregate(family_records));
    return records.size();
  };

  const auto t0 = std::chrono::steady_clock::now();
  size_t episodes = 0;
  if (o.service.enabled()) {
    mapfw::app::EvalServiceOptions service = o.service;
    // In the jobs' spec; fp32 (the default) as an empty field, as a spec without it reads.
    if (mapfw::model::parse_precision(o.precision) != mapfw::model::kDefaultPrecision) service.precision = o.precision;
    service.model = o.model;
    service.time_limit_ms = o.time_limit_ms;
    service.worker_threads = o.threads_opt->count() > 0 ? o.threads : 1;
    service.interrupted = [] { return mapfw::app::Interrupt::requested(); };
    if (out && !out->earlier().empty())
      std::cerr << "note: a job runs every episode of its family: those already in " << o.out << " run again and are not written twice\n";
    const auto run = mapfw::app::run_eval_through_service(suite, solvers, service);
    for (size_t f = 0; f < run.families.size(); ++f) {
      std::vector<ev::SuiteRecord> fresh;  // not already in the file
      for (const auto& r : run.families[f])
        if (!out || !out->holds(mapfw::app::episode_identity(r))) fresh.push_back(r);
      for (const auto& r : fresh) keep(r);
      episodes += report_family(suite.families[f], fresh);
    }
    if (!run.where.empty()) std::cout << "\nresults stored in " << run.where << "\n";
    if (run.interrupted) throw interrupted(episodes);
    run.throw_if_failed();
  } else {
    ev::EvalConfig base;
    base.options.time_limit_ms = o.time_limit_ms;
    base.options.model_path = o.model;
    base.options.precision = mapfw::app::precision_of(o.precision);
    base.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    base.stop = [] { return mapfw::app::Interrupt::requested(); };
    for (const auto& fam : suite.families) {
      std::vector<ev::SuiteRecord> family_records;
      for (const auto& name : solvers) {
        base.solver = name;
        std::string model_hash;
        if (out && !out->earlier().empty()) {
          ev::ModelCache models;
          model_hash = ev::solver_model_hash(name, base.options, models);
        }
        const std::string solver = ev::canonical_solver_name(name);
        base.skip = [&](const ev::EpisodeTask& t) {
          return out && out->holds(mapfw::app::episode_identity(episode_of(suite, fam, solver, model_hash, t)));
        };
        base.on_record = [&](size_t, const ev::EpisodeRecord& r) {
          family_records.push_back({suite.name, fam.name, r});
          keep(family_records.back());
        };
        mapfw::app::ProgressLine progress(fam.name + " " + name);
        try {
          ev::run_suite_family(suite, fam, base,
                               [&](const ev::RunProgress& p) { progress.update_work(p.work, p.done, p.total); });
        } catch (const ev::Interrupted&) {
          progress.finish();
          throw interrupted(episodes + family_records.size());
        }
        progress.finish();
      }
      episodes += report_family(fam, family_records);
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "\n" << episodes << " episode(s) in " << seconds << " s" << (o.out.empty() ? "" : ", written to " + o.out) << "\n";
}

const bool registered = mapfw::app::register_command({"eval", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("eval", "Evaluate step-wise solvers on a suite or on maps; prints CSR/ISR/SoC/makespan tables");
  auto* suite_opt =
      cmd->add_option("--suite", opts->suite, "built-in suite (see --list-suites) or suite / pogema-toolbox config file");
  auto* out_opt = cmd->add_option("--out", opts->out,
                                  "write one JSON line per episode to this file as each ends (input of `mapfw report`); "
                                  "an existing file is refused unless --resume or --force");
  auto* resume_opt = cmd->add_flag("--resume", opts->resume,
                                   "with --out: run only the episodes the file does not hold yet (after checking that it "
                                   "holds this run's episodes), append them")
                         ->needs(out_opt);
  cmd->add_flag("--force", opts->force, "with --out: overwrite an existing file")->needs(out_opt)->excludes(resume_opt);
  // Options that only mean something with a suite, and those that only mean something without
  // one: given with the other, they would be ignored, so they are usage errors.
  cmd->add_option("--maps-dir", opts->maps_dir, "with --suite: folder of .map files for suites that use ${maps_dir} (movingai)")
      ->needs(suite_opt);
  cmd->add_option("--osm", opts->osm, "with --suite: OSM extract for suites that use ${osm} (europe)")->needs(suite_opt);
  cmd->add_option("--set", opts->sets, "with --suite: NAME=VALUE for ${NAME} in a suite file (repeatable)")->needs(suite_opt);
  cmd->add_option("--crop", opts->crop, "with a pogema config: cut --maps / --maps-dir maps into NxN tiles first")
      ->needs(suite_opt)
      ->check(mapfw::app::positive_number());
  cmd->add_option("--family", opts->family, "without --suite: generate maps of this family (random, mazes, warehouse, puzzles, empty)")
      ->excludes(suite_opt);
  cmd->add_option("--maps", opts->maps, "without --suite: a .map or maps.yaml file; with a pogema config: where its maps are");
  cmd->add_option("--count", opts->count, "without --suite: number of maps (generated, or the first K of --maps)")
      ->capture_default_str()
      ->excludes(suite_opt)
      ->check(mapfw::app::within(mapfw::app::kMapsBound));
  cmd->add_option("--map-seed,--seed", opts->seed, "without --suite: seed of the first map of --family (--seed: older spelling)")
      ->capture_default_str()
      ->excludes(suite_opt);
  opts->agents_opt = cmd->add_option("--agents", opts->agents, mapfw::app::list_help("agent counts, e.g. 8,16,32 (overrides the suite's)", mapfw::app::kAgentsBound));
  opts->seeds_opt = cmd->add_option("--seeds", opts->seeds, mapfw::app::list_help("instance seeds, e.g. 0 or 0-9 (overrides the suite's)", mapfw::app::kSeedBound));
  opts->steps_opt = cmd->add_option("--max-steps", opts->max_steps, "episode horizon (overrides the suite's)")->check(mapfw::app::within(mapfw::app::kHorizonBound));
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
