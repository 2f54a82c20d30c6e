#include "mapfw/eval/solver_registry.hpp"

#include <functional>
#include <map>
#include <mutex>
#include <stdexcept>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/eval/greedy_policy.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/model/policies.hpp"
#include "mapfw/model/policy_spec.hpp"
#include "mapfw/solvers/pibt_policy.hpp"

namespace mapfw::eval {

namespace {

struct Entry {
  SolverInfo info;
  std::function<std::unique_ptr<BatchPolicy>(const SolverOptions&, ModelCache&)> make;
};

std::unique_ptr<BatchPolicy> per_episode(PolicyFactory f) { return std::make_unique<PerEpisodeBatch>(std::move(f)); }

std::shared_ptr<model::Engine> engine_for(const SolverOptions& o, ModelCache& models) {
  return models.get(o.model_path, o.threads, o.precision).engine;
}

const std::vector<Entry>& entries() {
  static const std::vector<Entry> all = [] {
    std::vector<Entry> e;
    e.push_back({{"greedy", "each agent steps along its own shortest path, ignoring the others"},
                 [](const SolverOptions&, ModelCache&) { return per_episode([] { return std::make_unique<GreedyPolicy>(); }); }});
    e.push_back({{"pibt", "PIBT with swap, one step per simulator step (priorities carried over)"},
                 [](const SolverOptions&, ModelCache&) { return per_episode([] { return solvers::make_pibt_policy(); }); }});
    e.push_back({{"lacam", "LaCAM* plans once per episode within the time limit, then the agents follow the plan"},
                 [](const SolverOptions& o, ModelCache&) {
                   solvers::SolveOptions so;
                   so.time_limit_ms = o.time_limit_ms;
                   so.threads = o.threads;
                   return per_episode([so] { return solvers::make_lacam_policy(so); });
                 }});
    // Listed for --list-solvers; make_solver also accepts any H, "+sample" and "+shield" (policy_spec.hpp).
    for (const char* n : {"mapfw-fast", "mapfw-slow2", "mapfw-think2"})
      e.push_back({{n, "MAPF-World (needs --model): " + std::string(n == std::string("mapfw-fast") ? "Fast, policy head only"
                                                              : n == std::string("mapfw-slow2") ? "Slow(2), world-predicted neighbour greedy bits"
                                                                                               : "Thinking(2), acts on its own predicted observation")},
                   [n](const SolverOptions& o, ModelCache& models) {
                     if (o.model_path.empty()) throw std::invalid_argument(std::string("solver '") + n + "' needs --model FILE");
                     return std::unique_ptr<BatchPolicy>(model::make_model_batch_policy(n, engine_for(o, models)));
                   }});
    // Not one of the paper's modes, so listed (and recorded) under its own name.
    e.push_back({{"mapfw-fast+shield",
                  "MAPF-World Fast behind a collision shield (needs --model): the action logits are the agents' "
                  "preferences in one PIBT step, so no move is ever reverted"},
                 [](const SolverOptions& o, ModelCache& models) {
                   if (o.model_path.empty()) throw std::invalid_argument("solver 'mapfw-fast+shield' needs --model FILE");
                   return std::unique_ptr<BatchPolicy>(model::make_model_batch_policy("mapfw-fast+shield", engine_for(o, models)));
                 }});
    return e;
  }();
  return all;
}


}  // namespace

bool solver_is_model(const std::string& name) {
  return model::is_model_solver(name);
}

std::string canonical_solver_name(const std::string& name) {
  if (model::is_model_solver(name)) return model::PolicySpec::parse(name).solver_name();
  return name;
}

std::string model_identity(const model::Weights& weights) { return model::content_sha256(weights); }

std::string solver_model_problem(const std::string& solver, std::string_view weight_file_bytes) {
  if (!model::is_model_solver(solver)) return "";
  const model::PolicySpec spec = model::PolicySpec::parse(solver);
  try {
    const model::Weights w = model::weights_from_bytes(weight_file_bytes, "model");
    if (spec.needs_world_head() && !w.config().world) return model::no_world_head_message(spec.solver_name());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

ModelCache::ModelCache() = default;
ModelCache::~ModelCache() = default;

ModelCache::Loaded ModelCache::get(const std::string& path, int threads, model::Precision precision) {
  std::lock_guard lock(mutex_);
  Loaded& slot = loaded_[{path, threads, precision}];
  if (!slot.engine) {
    model::EngineOptions eo;
    eo.threads = threads;
    eo.precision = precision;
    auto engine = model::load_engine(path, eo);
    slot = {engine, model_identity(engine->weights())};
  }
  return slot;
}

size_t ModelCache::loaded() const {
  std::lock_guard lock(mutex_);
  return loaded_.size();
}

std::string solver_model_hash(const std::string& name, const SolverOptions& options, ModelCache& models) {
  if (model::is_model_solver(name) && !options.model_path.empty())
    return models.get(options.model_path, options.threads, options.precision).identity;
  return "";
}

std::vector<SolverInfo> list_solvers() {
  std::vector<SolverInfo> out;
  for (const auto& e : entries()) out.push_back(e.info);
  return out;
}

bool solver_exists(const std::string& name) {
  for (const auto& e : entries())
    if (e.info.name == name) return true;
  if (model::is_model_solver(name)) return true;
  return false;
}

std::unique_ptr<BatchPolicy> make_solver(const std::string& name, const SolverOptions& options) {
  ModelCache models;  // the solver keeps its engine
  return make_solver(name, options, models);
}

std::unique_ptr<BatchPolicy> make_solver(const std::string& name, const SolverOptions& options, ModelCache& models) {
  for (const auto& e : entries())
    if (e.info.name == name) return e.make(options, models);
  if (model::is_model_solver(name)) {
    if (options.model_path.empty())
      throw std::invalid_argument("solver '" + name + "' needs a MAPF-World weight file (--model FILE)");
    return model::make_model_batch_policy(name, engine_for(options, models));
  }
  std::string known;
  for (const auto& e : entries()) known += (known.empty() ? "" : ", ") + e.info.name;
  known += ", mapfw-fast, mapfw-slow<H>, mapfw-think<H> (+sample, +shield)";
  throw std::invalid_argument("unknown solver '" + name + "' (known: " + known + ")");
}

}  // namespace mapfw::eval
