#pragma once
// Runs a solver over maps x agent counts x seeds in the simulator, in parallel,
// and aggregates the episodes into per-agent-count tables (SPEC §3 metrics with
// 95% confidence intervals).
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_spec.hpp"
#include "mapfw/core/metrics.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/eval/episode_results.hpp"
#include "mapfw/eval/solver_registry.hpp"

namespace mapfw::eval {

struct EpisodeTask {
  int map_index = 0;
  int agents = 0;
  uint64_t seed = 0;
};

struct EvalConfig {
  std::vector<MapSpec> maps;
  std::vector<int> agents;
  std::vector<uint64_t> seeds = {0};
  SimConfig sim;
  std::string solver = "greedy";
  SolverOptions options;
  int threads = 1;       // episodes run on this many threads
  int batch_size = 16;   // episodes a thread hands its solver at once
  // Called (serialised) with each task's index and record as soon as it and every task before it
  // have finished, so a caller can keep results while the run goes on, in task order.
  std::function<void(size_t task, const EpisodeRecord&)> on_record;
  // Polled before each batch: true ends the run early. The finished records not yet handed to
  // on_record are handed to it then (in task order, with gaps), and run_tasks throws Interrupted.
  std::function<bool()> stop;
  // run_eval leaves out the tasks for which this is true (e.g. already in a results file).
  std::function<bool(const EpisodeTask&)> skip;
};

// A run ended early by EvalConfig::stop.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

// Every (map, agents, seed) combination, agents outermost so partial results come per table row.
std::vector<EpisodeTask> expand_tasks(const EvalConfig& config);

// How far a run is. Reported (serialised) when a batch ends and after every simulator step of a
// running batch, so that a batch of many long episodes (a model's) is not silent for minutes.
struct RunProgress {
  size_t done = 0;   // episodes finished
  size_t total = 0;  // episodes in the run
  // The share of the run's episode steps done, 0 to 1: a finished episode counts its whole
  // horizon (however early it ended), a running one the steps it has taken. What a rate and an
  // ETA are read from; it only grows.
  double work = 0;
};
using Progress = std::function<void(const RunProgress&)>;
// Records in task order; throws std::invalid_argument for an unknown solver.
std::vector<EpisodeRecord> run_tasks(const EvalConfig& config, const std::vector<EpisodeTask>& tasks,
                                     const Progress& progress = {});
std::vector<EpisodeRecord> run_eval(const EvalConfig& config, const Progress& progress = {});

struct TableRow {
  std::string solver;
  std::string instance_scheme = kInstanceScheme;
  int agents = 0;
  int episodes = 0;
  int skipped = 0;
  Summary csr, isr, soc, makespan, wall_ms;
};
// One row per (solver, instance scheme, agent count), sorted in that order:
// episodes of different instance schemes are never averaged together.
std::vector<TableRow> aggregate(const std::vector<EpisodeRecord>& records);
std::string format_table(const std::vector<TableRow>& rows);

}  // namespace mapfw::eval
