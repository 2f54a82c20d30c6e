#pragma once
// Solver names -> step-wise batch policies. Every evaluation (the `mapfw eval`
// command, the service's workers) builds its solvers here, so a name means the
// same thing everywhere and is what the results record.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "mapfw/core/policy.hpp"

namespace mapfw::eval {

struct SolverOptions {
  int time_limit_ms = 1000;   // budget of planning solvers per episode
  std::string model_path;     // weight file of MAPF-World solvers
  int threads = 1;            // threads a solver may use inside one batch
};

struct SolverInfo {
  std::string name;
  std::string description;
};

// Known solver names (e.g. "greedy", "pibt", "lacam", "mapfw-fast", ...).
std::vector<SolverInfo> list_solvers();
bool solver_exists(const std::string& name);
// Throws std::invalid_argument naming the solver when it is unknown or cannot be built.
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
// SHA-256 (64 lowercase hex digits) of its weight file's bytes -- the identity the
// service uploads, fetches and caches it by, and what `sha256sum FILE` prints.
// (The FNV-1a checksum inside the file is an integrity check, not a name.)
std::string model_identity(std::string_view weight_file_bytes);
// model_identity of the weight file a solver's engine runs on ("" for solvers
// without a model). Computed once per loaded engine, over the bytes it was built
// from; called while the solver lives, it names exactly what the solver runs.
std::string solver_model_hash(const std::string& name, const SolverOptions& options);

}  // namespace mapfw::eval
