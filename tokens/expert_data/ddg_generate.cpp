// On-policy rows for a list of instances: rollouts batch by batch, labels in
// parallel, filtering in instance order, shard files.
#include <atomic>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <thread>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/tokens/ddg.hpp"

namespace mapfw::tokens {

namespace fs = std::filesystem;

namespace {

void check_options(const DdgOptions& o) {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("on-policy rows: ") + what);
  };
  require(o.horizon > 0, "the horizon must be positive");
  require(o.probe_every > 0, "probe_every must be positive");
  require(o.label_steps > 0, "label_steps must be positive");
  require(o.batch > 0 && o.threads > 0 && o.instances_per_shard > 0, "batch, threads and instances per shard must be positive");
  require(o.max_divergences >= 0, "max_divergences must not be negative");
  require(o.probe_ms > 0 && o.label_ms > 0 && o.instance_expert_ms > 0, "expert budgets must be positive");
  require(o.horizon + o.label_steps < 65536, "steps must fit the shards' 16-bit step column");
}

// A folder that already holds shards would mix two runs' rows under one name.
void check_out_dir(const std::string& dir) {
  if (dir.empty()) throw InputError("--out", 0, "no output folder");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw InputError(dir, 0, "cannot create the output folder" + (ec ? ": " + ec.message() : ""));
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".mapfw")
      throw InputError(dir, 0, "already holds shard files (" + entry.path().filename().string() +
                                   "); on-policy rows go to a folder of their own");
}

}  // namespace

DdgSummary generate_ddg(const std::vector<MapSpec>& maps, const std::vector<ExpertTask>& tasks, BatchPolicy& policy,
                        const DdgOptions& options, const std::function<void(const DdgProgress&)>& progress) {
  check_options(options);
  // Every instance first, so that a bad one stops the run before any work.
  std::vector<Instance> instances;
  instances.reserve(tasks.size());
  for (const ExpertTask& t : tasks) {
    if (t.map < 0 || static_cast<size_t>(t.map) >= maps.size())
      throw std::invalid_argument("on-policy rows: task refers to map " + std::to_string(t.map) + " of " +
                                  std::to_string(maps.size()));
    instances.push_back(make_instance(maps[t.map], t.agents, t.seed));
  }
  check_out_dir(options.out_dir);

  DdgSummary summary;
  DdgProgress prog;
  prog.instances_total = tasks.size();
  RowFilter filter(options.max_per_action);
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const size_t per_shard = static_cast<size_t>(options.instances_per_shard);
  std::unique_ptr<ShardWriter> writer;
  size_t writer_group = 0;
  const auto close_writer = [&] {
    if (!writer) return;
    writer->close();
    summary.shard_paths.push_back(shard_path(options.out_dir, writer_group));
    writer.reset();
  };

  for (size_t begin = 0; begin < tasks.size(); begin += static_cast<size_t>(options.batch)) {
    if (options.total_expert_s > 0 && summary.expert_s >= options.total_expert_s) {
      summary.instances_skipped = tasks.size() - begin;
      break;
    }
    const size_t end = std::min(tasks.size(), begin + static_cast<size_t>(options.batch));
    std::vector<const Grid*> grids;
    std::vector<Instance> batch;
    std::vector<uint64_t> seeds;
    for (size_t k = begin; k < end; ++k) {
      grids.push_back(&maps[tasks[k].map].grid);
      batch.push_back(instances[k]);
      seeds.push_back(tasks[k].seed);
    }
    const auto rollout_start = std::chrono::steady_clock::now();
    const std::vector<Rollout> rollouts = rollout_episodes(grids, batch, seeds, policy, options);
    summary.rollout_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - rollout_start).count();

    // Labels in parallel: each instance's result depends on nothing but its rollout.
    std::vector<DdgInstanceResult> results(end - begin);
    std::atomic<size_t> next{0};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    const auto work = [&] {
      for (size_t k; (k = next++) < results.size();) {
        try {
          results[k] = label_instance(rollouts[k].states, rollouts[k].solved, tasks[begin + k].seed, options);
        } catch (...) {
          std::lock_guard lock(failure_mutex);
          if (!failure) failure = std::current_exception();
        }
      }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < std::min<int>(options.threads, static_cast<int>(results.size())); ++i) pool.emplace_back(work);
    work();
    for (auto& th : pool) th.join();
    if (failure) std::rethrow_exception(failure);

    // Filtering and writing in instance order keep the output independent of the thread count.
    for (size_t k = 0; k < results.size(); ++k) {
      const size_t index = begin + k;
      const ExpertTask& t = tasks[index];
      const MapSpec& map = maps[t.map];
      const DdgInstanceResult& res = results[k];
      if (!writer || writer_group != index / per_shard) {
        close_writer();
        writer_group = index / per_shard;
        writer = std::make_unique<ShardWriter>(shard_path(options.out_dir, writer_group), options.block_rows);
      }
      ShardRows kept;
      for (size_t r = 0; r < res.rows.size(); ++r) {
        switch (filter.offer(res.rows.obs_row(r), res.rows.action[r])) {
          case RowFilter::Verdict::Kept:
            kept.add(res.rows.obs_row(r), res.rows.next_row(r), res.rows.action[r], 0, res.rows.agent[r], res.rows.step[r]);
            break;
          case RowFilter::Verdict::Duplicate: ++summary.rows_duplicate; break;
          case RowFilter::Verdict::Capped: ++summary.rows_capped; break;
        }
      }
      if (kept.size() > 0) {
        // The episode table records the model's rollout: its length and SoC.
        const Simulator& last = rollouts[k].states.back().sim;
        ShardEpisode meta{instance_id(map.name, t.agents, t.seed), map.name, map.grid.hash(), t.seed,
                          static_cast<uint32_t>(t.agents), static_cast<uint32_t>(res.model_steps), last.metrics().soc};
        const uint32_t e = writer->add_episode(meta);
        for (uint32_t& ep : kept.episode) ep = e;
        writer->add_rows(kept);
      }
      ++summary.instances;
      summary.model_solved += res.model_solved ? 1 : 0;
      summary.divergences_found += static_cast<size_t>(res.divergences_found);
      summary.divergences += res.divergence_t.size();
      summary.rows_labelled += res.rows.size();
      summary.rows_kept += kept.size();
      summary.expert_s += res.expert_ms / 1000.0;
      ++prog.instances_done;
      prog.divergences = summary.divergences;
      prog.rows_kept = summary.rows_kept;
      prog.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (progress) progress(prog);
    }
  }
  close_writer();
  summary.shards = summary.shard_paths.size();
  summary.rows_per_action = filter.kept_per_action();
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return summary;
}

}  // namespace mapfw::tokens
