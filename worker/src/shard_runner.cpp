#include "mapfw/worker/shard_runner.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <stdexcept>
#include <thread>

#include "mapfw/eval/runner.hpp"
#include "mapfw/model/precision.hpp"
#include "mapfw/proto/episode_row.hpp"

namespace mapfw::worker {
namespace {

// Episodes handed to a solver at once (a batch policy puts them in one pass).
constexpr int kBatch = 16;

eval::SolverOptions solver_options(const v1::JobSpec& spec, const v1::SolverSpec& solver, const ModelLocator& models) {
  eval::SolverOptions options;
  if (spec.time_limit_ms() > 0) options.time_limit_ms = spec.time_limit_ms();
  if (!solver.model_hash().empty()) {
    if (!models) throw std::runtime_error("solver " + solver.name() + " needs model " + solver.model_hash());
    options.model_path = models(solver.model_hash());
  }
  options.threads = 1;
  if (!spec.precision().empty()) {
    options.precision = model::parse_precision(spec.precision());  // validated with the spec
    if (!model::cpu_supports(options.precision))
      throw std::runtime_error("precision " + spec.precision() + ": this worker's CPU lacks the instructions (" +
                               (options.precision == model::Precision::Bf16 ? "AVX512_BF16" : "AVX512_VNNI") + ")");
  }
  return options;
}

}  // namespace

std::vector<v1::EpisodeRow> run_eval_shard(const ShardWork& work, const ModelLocator& models,
                                           const std::atomic<bool>* abort, int pause_ms) {
  const v1::JobSpec& spec = *work.spec;
  // The shard's episodes grouped by solver, each group in episode order.
  std::map<int, std::vector<int64_t>> by_solver;
  for (int64_t e = work.first_episode; e < work.first_episode + work.episode_count; ++e)
    by_solver[proto::episode_key(spec, e).solver].push_back(e);

  std::vector<v1::EpisodeRow> rows;
  for (const auto& [solver_index, episodes] : by_solver) {
    const v1::SolverSpec& solver = spec.solvers(solver_index);
    eval::EvalConfig config;
    // Only the maps this group touches (consecutive episodes share maps).
    std::map<int, int> local;
    for (int64_t e : episodes) {
      const int m = proto::episode_key(spec, e).map;
      if (local.emplace(m, static_cast<int>(config.maps.size())).second) config.maps.push_back(work.maps->maps[m]);
    }
    config.sim.max_steps = spec.horizon();
    config.sim.on_target = spec.on_target_finish() ? OnTarget::Finish : OnTarget::Nothing;
    config.solver = solver.name();
    config.options = solver_options(spec, solver, models);
    config.threads = 1;
    config.batch_size = kBatch;
    for (size_t begin = 0; begin < episodes.size(); begin += kBatch) {
      if (abort && abort->load()) return rows;
      const size_t end = std::min(episodes.size(), begin + kBatch);
      std::vector<eval::EpisodeTask> tasks;
      for (size_t k = begin; k < end; ++k) {
        const auto key = proto::episode_key(spec, episodes[k]);
        tasks.push_back({local.at(key.map), key.agents, key.seed});
      }
      const auto records = eval::run_tasks(config, tasks);
      for (size_t k = begin; k < end; ++k) {
        eval::SuiteRecord rec{"", work.maps->family, records[k - begin]};
        // The record names the model by its content (eval::model_identity of the weights the
        // engine runs), as an in-process run does; the job's hash is the file's, the key it
        // was fetched and checked by.
        // An episode that did not run (a record with an error) throws: it fails the shard.
        rows.push_back(proto::to_episode_row(rec, episodes[k], work.shard_index));
        if (pause_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
        if (abort && abort->load() && k + 1 < episodes.size()) return rows;  // partial: the caller gives it back
      }
    }
  }
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.episode_index() < b.episode_index(); });
  return rows;
}

std::vector<v1::EpisodeRow> run_eval_job(const v1::JobSpec& spec_in, const ModelLocator& models) {
  const v1::JobSpec spec = proto::with_defaults(spec_in);
  const proto::JobMaps maps = proto::validate_job_spec(spec);
  ShardWork work{&spec, &maps, 0, static_cast<int32_t>(proto::episode_count(spec, maps.maps.size())), 0};
  return run_eval_shard(work, models);
}

}  // namespace mapfw::worker
