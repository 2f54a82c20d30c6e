// Expert data generation: tasks into a sink (generate_into), and into resumable shard files, groups of
// tasks in parallel (generate_expert_shards).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <thread>

#include "mapfw/core/episode_grid.hpp"
#include "mapfw/tokens/expert_data.hpp"

namespace mapfw::tokens {

std::vector<ExpertTask> plan_tasks(size_t maps, const std::vector<int>& agents, const std::vector<uint64_t>& seeds) {
  // The service's numbering with one solver, so a datagen job's episode i is task i here.
  const EpisodeGrid grid{static_cast<int64_t>(maps), static_cast<int64_t>(agents.size()),
                         static_cast<int64_t>(seeds.size()), 1};
  std::vector<ExpertTask> tasks;
  tasks.reserve(static_cast<size_t>(grid.count()));
  for (int64_t i = 0; i < grid.count(); ++i) {
    const EpisodePlace p = grid.at(i);
    tasks.push_back({static_cast<int>(p.map), agents[p.agent], seeds[p.seed]});
  }
  return tasks;
}

std::string shard_path(const std::string& out_dir, size_t group) {
  char name[32];
  std::snprintf(name, sizeof name, "shard-%05zu.mapfw", group);
  return (std::filesystem::path(out_dir) / name).string();
}

void ShardSink::add(const EpisodeRows& episode) {
  const uint32_t index = writer_.add_episode(episode.episode);
  ShardRows rows = episode.rows;
  for (uint32_t& e : rows.episode) e = index;
  writer_.add_rows(rows);
}

void generate_into(const std::vector<MapSpec>& maps, std::span<const ExpertTask> tasks, int horizon,
                   const ExpertOptions& expert, DistanceCaches& distances, ExpertSink& sink,
                   const std::function<void(const EpisodeRows&)>& done) {
  for (const ExpertTask& t : tasks) {
    const EpisodeRows ep = expert_episode(maps.at(static_cast<size_t>(t.map)), t.agents, t.seed, horizon, expert, distances);
    if (ep.ok()) sink.add(ep);
    if (done) done(ep);
  }
  sink.close();
}

GenerateSummary generate_expert_shards(const std::vector<MapSpec>& maps, const std::vector<ExpertTask>& tasks,
                                 const GenerateOptions& options) {
  std::filesystem::create_directories(options.out_dir);
  const size_t per_shard = static_cast<size_t>(std::max(options.instances_per_shard, 1));
  const size_t groups = (tasks.size() + per_shard - 1) / per_shard;
  for (const ExpertTask& t : tasks)
    if (t.map < 0 || static_cast<size_t>(t.map) >= maps.size())
      throw std::invalid_argument("dataset task refers to map " + std::to_string(t.map) + " of " + std::to_string(maps.size()));

  GenerateSummary summary;
  summary.shards = groups;
  for (size_t g = 0; g < groups; ++g) summary.shard_paths.push_back(shard_path(options.out_dir, g));
  GenerateProgress progress;
  progress.instances_total = tasks.size();
  std::mutex mutex;
  std::atomic<size_t> next_group{0};
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  auto report = [&](size_t instances, size_t solved, uint64_t rows, bool generated) {
    std::lock_guard lock(mutex);
    progress.instances_done += instances;
    progress.solved += solved;
    progress.rows += rows;
    summary.instances += instances;
    summary.solved += solved;
    summary.rows += rows;
    if (generated) summary.rows_generated += rows;
    progress.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (options.progress) options.progress(progress);
  };

  std::exception_ptr failure;
  DistanceCaches distances;  // the threads' episodes on one map share its tables
  auto worker = [&] {
    try {
      for (size_t g; (g = next_group++) < groups;) {
        const size_t begin = g * per_shard, end = std::min(tasks.size(), begin + per_shard);
        const std::string path = summary.shard_paths[g];
        if (std::filesystem::exists(path)) {
          try {
            const ShardReader done(path);  // complete from an earlier run: keep it
            {
              std::lock_guard lock(mutex);
              ++summary.shards_skipped;
            }
            report(end - begin, done.episodes().size(), done.rows(), false);
            continue;
          } catch (const std::exception&) {
            // Unreadable leftovers are regenerated.
          }
        }
        ShardWriter writer(path, options.block_rows);
        ShardSink sink(writer);
        generate_into(maps, std::span(tasks).subspan(begin, end - begin), options.horizon, options.expert, distances,
                      sink, [&](const EpisodeRows& ep) { report(1, ep.ok() ? 1 : 0, ep.rows.size(), true); });
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      if (!failure) failure = std::current_exception();
      next_group = groups;  // the others stop after their current group
    }
  };
  const int threads = std::max(1, std::min<int>(options.threads, static_cast<int>(std::max<size_t>(groups, 1))));
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return summary;
}

}  // namespace mapfw::tokens
