// mapfw submit: send an eval (or datagen) job to a coordinator; prints its id.
#include <filesystem>
#include <iostream>
#include <memory>

#include <google/protobuf/util/json_util.h>

#include "cli_util.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "precision_option.hpp"
#include "command_registry.hpp"
#include "model_check.hpp"
#include "service_cli.hpp"

namespace {

struct Options {
  mapfw::app::service_cli::Connection connection;
  std::string spec_file, kind = "eval", name, family, agents = "8,16,32", seeds = "0", model;
  std::vector<std::string> maps, scens, solvers;
  int count = 16, horizon = 128, shard_size = 16, max_attempts = 3;
  uint64_t map_seed = 0;
  int time_limit_ms = 0;
  std::string precision;
  bool finish = false, json = false;
};

// The solvers of --solver values: each a comma list as in `mapfw eval` ("pibt,greedy"), an item
// "NAME:key=value" giving a solver its parameters; an item "key=value" with no name goes on with
// the parameters of the solver before it ("lacam:a=1,b=2,pibt" is lacam {a, b} and pibt). The only
// key an older coordinator knew, time_limit_ms, is now the job's --time-limit-ms; as a parameter
// it is folded into that (proto::with_defaults) or refused when two solvers give two budgets.
std::vector<mapfw::v1::SolverSpec> parse_solvers(const std::vector<std::string>& values) {
  std::vector<mapfw::v1::SolverSpec> out;
  for (const std::string& value : values) {
    bool params_go_on = false;  // within this value, after a NAME:key=value item
    for (const std::string& item : mapfw::app::split_list(value, "--solver")) {
      const size_t colon = item.find(':'), eq = item.find('=');
      if (eq == std::string::npos) {  // a name alone (also "slow:2", eval's spelling of mapfw-slow2)
        out.emplace_back().set_name(item);
        params_go_on = false;
        continue;
      }
      const bool named = colon != std::string::npos && colon < eq;  // NAME:key=value
      if (!named && !params_go_on)
        throw mapfw::app::CommandFailed("--solver " + value + ": '" + item + "' is a parameter without a solver (NAME:" +
                                            item + ")", mapfw::ExitCode::Usage);
      if (named) out.emplace_back().set_name(item.substr(0, colon));
      params_go_on = true;
      const std::string kv = named ? item.substr(colon + 1) : item;
      const size_t at = kv.find('=');
      if (at == 0) throw mapfw::app::CommandFailed("--solver " + value + ": '" + kv + "' is not key=value", mapfw::ExitCode::Usage);
      (*out.back().mutable_params())[kv.substr(0, at)] = kv.substr(at + 1);
    }
  }
  return out;
}

mapfw::v1::JobSpec spec_from_flags(const Options& o) {
  mapfw::v1::JobSpec spec;
  spec.set_spec_version(mapfw::proto::kSpecVersion);
  if (o.kind == "eval") spec.set_kind(mapfw::v1::EVAL);
  else if (o.kind == "datagen") spec.set_kind(mapfw::v1::DATAGEN);
  else throw mapfw::app::CommandFailed("--kind: must be eval or datagen", mapfw::ExitCode::Usage);
  spec.set_name(o.name);
  if (!o.maps.empty()) {
    auto* files = spec.mutable_instances()->mutable_files();
    files->set_family(o.family.empty() ? "custom" : o.family);
    for (const auto& path : o.maps) {
      auto* f = files->add_maps();
      f->set_name(std::filesystem::path(path).filename().string());
      f->set_content(mapfw::app::read_input_file("--maps", path, "the map"));
    }
    for (const auto& entry : o.scens) {
      const size_t eq = entry.find('=');
      if (eq == std::string::npos) throw mapfw::app::CommandFailed("--scen: expected MAP=FILE, got '" + entry + "'", mapfw::ExitCode::Usage);
      auto* s = files->add_scens();
      s->set_map_name(entry.substr(0, eq));
      s->set_content(mapfw::app::read_input_file("--scen", entry.substr(eq + 1), "the scenario"));
    }
  } else {
    if (o.family.empty()) throw mapfw::app::CommandFailed("give --family (generated maps) or --maps FILE", mapfw::ExitCode::Usage);
    auto* g = spec.mutable_instances()->mutable_generated();
    g->set_family(o.family);
    g->set_count(o.count);
    g->set_seed(o.map_seed);
  }
  for (int a : mapfw::app::parse_int_list(o.agents, "--agents", mapfw::app::kAgentsBound)) spec.add_agents(a);
  for (int s : mapfw::app::parse_int_list(o.seeds, "--seeds", mapfw::app::kSeedBound)) spec.add_seeds(static_cast<uint64_t>(s));
  spec.set_horizon(o.horizon);
  for (auto& s : parse_solvers(o.solvers)) *spec.add_solvers() = std::move(s);
  spec.set_shard_size(o.shard_size);
  spec.set_max_attempts(o.max_attempts);
  spec.set_on_target_finish(o.finish);
  spec.set_time_limit_ms(o.time_limit_ms);
  // fp32 (the default) as an empty field, as a spec without it reads.
  if (mapfw::model::parse_precision(o.precision) != mapfw::model::kDefaultPrecision) spec.set_precision(o.precision);
  return spec;
}

void run(const Options& o) {
  namespace sc = mapfw::app::service_cli;
  mapfw::v1::JobSpec spec;
  if (!o.spec_file.empty()) {
    const auto status = google::protobuf::util::JsonStringToMessage(mapfw::app::read_input_file("--spec", o.spec_file, "the job spec"), &spec);
    // A malformed spec is refused the same way, with the JSON parser's own account of it (the
    // field, or the text around a syntax error).
    if (!status.ok()) throw mapfw::app::CommandFailed(o.spec_file + ": not a JobSpec: " + status.ToString(), mapfw::ExitCode::Usage);
  } else {
    spec = spec_from_flags(o);
  }
  if (!o.model.empty()) {
    // Refused here, before connecting or uploading anything, as the coordinator would refuse it.
    std::vector<std::string> solvers;
    for (const auto& s : spec.solvers()) solvers.push_back(s.name());
    mapfw::app::check_model_for_solvers(o.model, solvers);
  }
  auto client = sc::connect(o.connection);
  sc::with_rpc_errors([&] {
    if (!o.model.empty()) {
      const auto uploaded = client.upload_model(o.model);
      // The model goes to every MAPF-World solver of the job.
      for (auto& s : *spec.mutable_solvers())
        if (mapfw::proto::solver_takes_model(s.name())) s.set_model_hash(uploaded.sha256());
      std::cerr << "model " << o.model << ": sha256 " << uploaded.sha256() << (uploaded.already_present() ? " (already on the coordinator)" : " (uploaded)") << "\n";
    }
    const auto reply = client.submit(spec);
    if (o.json) {
      std::cout << "{\"job_id\": " << reply.job_id() << ", \"shards\": " << reply.shards() << ", \"episodes\": " << reply.episodes()
                << "}" << std::endl;
    } else {
      std::cout << reply.job_id() << std::endl;
      std::cerr << "submitted job " << reply.job_id() << ": " << reply.shards() << " shard(s), " << reply.episodes()
                << " episode(s)\n";
    }
  });
}

const bool registered = mapfw::app::register_command({"submit", [](CLI::App& root) {
  auto o = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("submit", "Submit an eval or datagen job to a coordinator; prints the job id");
  mapfw::app::service_cli::add_connection_options(cmd, o->connection);
  cmd->add_option("--spec", o->spec_file, "the whole job as JSON (mapfw.v1.JobSpec); other job flags are ignored");
  cmd->add_option("--kind", o->kind, "eval or datagen");
  cmd->add_option("--name", o->name, "a name for the job");
  cmd->add_option("--family", o->family, "generated maps of this family (or the results label of --maps)");
  cmd->add_option("--count", o->count, "number of generated maps")->check(mapfw::app::within(mapfw::app::kMapsBound));
  cmd->add_option("--map-seed", o->map_seed, "seed of the first generated map");
  cmd->add_option("--maps", o->maps, "a .map or maps.yaml file sent with the job (repeatable)");
  cmd->add_option("--scen", o->scens, "MAP=FILE: a .scen for the map named MAP (repeatable)");
  cmd->add_option("--agents", o->agents, mapfw::app::list_help("agent counts, e.g. 8,16,32", mapfw::app::kAgentsBound));
  cmd->add_option("--seeds", o->seeds, mapfw::app::list_help("instance seeds, e.g. 0-9", mapfw::app::kSeedBound));
  cmd->add_option("--max-steps,--horizon", o->horizon, "episode horizon, as in eval (--horizon: older spelling)")
      ->capture_default_str()
      ->check(mapfw::app::within(mapfw::app::kHorizonBound));
  cmd->add_option("--solver", o->solvers,
                  "solver names, a comma list as in eval (pibt,greedy); NAME:key=value[,key=value] gives one its "
                  "parameters (repeatable; see mapfw eval --list-solvers)");
  cmd->add_option("--model", o->model, "weight file for MAPF-World solvers (uploaded, referenced by hash)");
  mapfw::app::add_precision_option(cmd, o->precision);
  cmd->add_option("--shard-size", o->shard_size, "episodes per shard");
  cmd->add_option("--max-attempts", o->max_attempts, "a shard failing this often is marked failed");
  cmd->add_option("--time-limit-ms", o->time_limit_ms, "planning budget per instance in ms (lacam, datagen; 0: the solvers' default)")
      ->check(mapfw::app::non_negative_number());
  cmd->add_flag("--finish", o->finish, "POGEMA on_target=finish (agents leave at their goal)");
  cmd->add_flag("--json", o->json, "print {job_id, shards, episodes} as JSON");
  cmd->callback([o] { run(*o); });
}, 62});

}  // namespace
