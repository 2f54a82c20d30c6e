#pragma once
// Solver names -> step-wise batch policies. Every evaluation (the `mapfw eval`
// command, the service's workers) builds its solvers here, so a name means the
// same thing everywhere and is what the results record.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <string_view>
#include <tuple>
#include <vector>

#include "mapfw/core/policy.hpp"
#include "mapfw/model/precision.hpp"

namespace mapfw::model {
class Engine;
class Weights;
}

namespace mapfw::eval {

struct SolverOptions {
  int time_limit_ms = 1000;   // budget of planning solvers per episode
  std::string model_path;     // weight file of MAPF-World solvers
  int threads = 1;            // threads a solver may use inside one batch
  model::Precision precision = model::kDefaultPrecision;  // MAPF-World solvers' matrix products
};

struct SolverInfo {
  std::string name;
  std::string description;
};

// Loaded MAPF-World engines, one per (weight file, threads, precision), each with its identity hashed over
// the very bytes the engine was built from (read_weights keeps the file), so that a file replaced
// while an evaluation runs cannot give its rows another model's name. An evaluation owns one and
// passes it to every solver it makes: its batches share the loaded weights, and the file is
// hashed once. An engine stays loaded as long as the cache or a solver holds it. Thread-safe.
class ModelCache {
 public:
  struct Loaded {
    std::shared_ptr<model::Engine> engine;
    std::string identity;  // model_identity of the weights the engine was built from
  };
  ModelCache();
  ~ModelCache();
  // Loads the weight file at the first call for (path, threads); throws InputError as load_engine.
  Loaded get(const std::string& path, int threads, model::Precision precision = model::kDefaultPrecision);
  size_t loaded() const;  // engines loaded so far

 private:
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, int, model::Precision>, Loaded> loaded_;
};

// Known solver names (e.g. "greedy", "pibt", "lacam", "mapfw-fast", ...).
std::vector<SolverInfo> list_solvers();
bool solver_exists(const std::string& name);
// Throws std::invalid_argument naming the solver when it is unknown or cannot be built. A
// MAPF-World solver's engine comes from `models`.
std::unique_ptr<BatchPolicy> make_solver(const std::string& name, const SolverOptions& options, ModelCache& models);
// One solver with a model cache of its own.
std::unique_ptr<BatchPolicy> make_solver(const std::string& name, const SolverOptions& options);
// MAPF-World solvers batch every agent of every episode into one forward pass
// and run multi-threaded themselves: the runner gives them one large batch.
bool solver_is_model(const std::string& name);
// Why `solver` cannot run the model in `weight_file_bytes` ("" when it can, or
// when the solver has no model): the weight file is not valid, or the solver's
// mode needs the world head and the model has none (a fast-only model). What
// `mapfw submit` and the coordinator check before a job is queued.
std::string solver_model_problem(const std::string& solver, std::string_view weight_file_bytes);
// The name recorded with results ("slow:2" -> "mapfw-slow2").
std::string canonical_solver_name(const std::string& name);
// A MAPF-World model's name in every result row, report, JSON line and log: the
// SHA-256 of its canonical content (model::content_sha256: configuration and
// tensors), so a model keeps its name through export and import. The SHA-256 of
// the weight file, what `sha256sum FILE` prints and the key the service uploads,
// fetches and caches a model by, is its provenance; the FNV-1a checksum inside
// the file is an integrity check. Neither is a name.
std::string model_identity(const model::Weights& weights);
// model_identity of the weights a solver's engine runs on ("" for solvers
// without a model): the identity `models` holds for it, computed once per loaded
// engine over the weights it was built from, so with the cache the solver was made
// with it names exactly what the solver runs.
std::string solver_model_hash(const std::string& name, const SolverOptions& options, ModelCache& models);

}  // namespace mapfw::eval
