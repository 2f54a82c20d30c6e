#include "mapfw/eval/runner.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "mapfw/core/instance.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/eval/text_table.hpp"

namespace mapfw::eval {

std::vector<EpisodeTask> expand_tasks(const EvalConfig& config) {
  std::vector<EpisodeTask> tasks;
  for (int n : config.agents)
    for (int m = 0; m < static_cast<int>(config.maps.size()); ++m)
      for (uint64_t s : config.seeds) tasks.push_back({m, n, s});
  return tasks;
}

std::vector<EpisodeRecord> run_tasks(const EvalConfig& config, const std::vector<EpisodeTask>& tasks, const Progress& progress) {
  if (!solver_exists(config.solver)) make_solver(config.solver, config.options);  // throws with the known names
  std::vector<EpisodeRecord> records(tasks.size());
  std::atomic<size_t> next{0}, done{0};
  std::atomic<bool> stopped{false};
  std::mutex progress_mutex;
  // Guarded by progress_mutex: which records are finished, and how many lead ones went to on_record.
  std::vector<char> finished(tasks.size(), 0);
  size_t handed = 0;
  auto hand_over = [&](bool with_gaps) {
    if (!config.on_record) return;
    for (size_t k = handed; k < tasks.size(); ++k) {
      if (finished[k] == 0 && !with_gaps) break;
      if (finished[k] != 1) continue;
      config.on_record(k, records[k]);
      finished[k] = 2;  // handed
    }
    while (handed < tasks.size() && finished[handed] == 2) ++handed;
  };
  std::exception_ptr failure;
  int threads = std::max(1, std::min<int>(config.threads, static_cast<int>(tasks.size())));
  // Progress in episode steps: each finished episode counts its horizon, and each thread's running
  // batch (batch_steps[t], guarded by progress_mutex) its finished episodes' horizons and its
  // running ones' steps so far.
  const uint64_t horizon = static_cast<uint64_t>(std::max(1, config.sim.max_steps));
  std::vector<uint64_t> batch_steps(static_cast<size_t>(threads), 0);
  size_t finished_episodes = 0;
  auto report = [&] {  // with progress_mutex held
    if (!progress) return;
    uint64_t steps = finished_episodes * horizon;
    for (uint64_t b : batch_steps) steps += b;
    const double all = static_cast<double>(tasks.size()) * static_cast<double>(horizon);
    progress({finished_episodes, tasks.size(), all > 0 ? std::min(1.0, static_cast<double>(steps) / all) : 1.0});
  };
  size_t batch = static_cast<size_t>(std::max(1, config.batch_size));
  SolverOptions options = config.options;
  const std::string solver_name = canonical_solver_name(config.solver);
  if (solver_is_model(config.solver)) {
    // The engine parallelises each forward pass; one runner thread feeds it batches
    // of many episodes so that every agent of every episode shares a pass.
    options.threads = threads;
    threads = 1;
    batch = std::max<size_t>(batch, 64);
  }
  // The solvers share one engine (and its identity, the name recorded: that of the
  // bytes they run on) through the run's model cache.
  ModelCache models;
  std::vector<std::unique_ptr<BatchPolicy>> solvers;
  for (int t = 0; t < threads; ++t) solvers.push_back(make_solver(config.solver, options, models));
  const std::string model_hash = solver_model_hash(config.solver, options, models);
  // What the engine runs (fp32 where the CPU lacks the instructions asked for).
  const std::string precision =
      model_hash.empty() ? "" : model::precision_name(models.get(options.model_path, options.threads, options.precision).engine->precision());
  // The episodes of one map that run at the same time read one distance cache, which their
  // simulators carry to the solver (its planner, encoder, shield).
  DistanceCaches distances;
  auto worker = [&](BatchPolicy& solver, size_t thread) {
    try {
      std::vector<Simulator> sims;
      std::vector<uint64_t> seeds;
      std::vector<size_t> index;
      while (true) {
        if (config.stop && config.stop()) {
          stopped = true;
          break;
        }
        const size_t begin = next.fetch_add(batch);
        if (begin >= tasks.size()) break;
        const size_t end = std::min(tasks.size(), begin + batch);
        sims.clear();
        seeds.clear();
        index.clear();
        for (size_t k = begin; k < end; ++k) {
          const EpisodeTask& task = tasks[k];
          const MapSpec& map = config.maps.at(task.map_index);
          EpisodeRecord& r = records[k];
          r.solver = solver_name;
          r.model_hash = model_hash;
          r.precision = precision;
          r.map_name = map.name;
          r.map_hash = map.grid.hash();
          r.agents = task.agents;
          r.seed = task.seed;
          r.max_steps = config.sim.max_steps;
          try {
            sims.emplace_back(map.grid, make_instance(map, task.agents, task.seed), config.sim, distances.of(map.grid));
            seeds.push_back(task.seed);
            index.push_back(k);
          } catch (const std::invalid_argument& e) {
            r.error = e.what();
          }
        }
        if (!sims.empty()) {
          // The batch's episodes that could not be built count as finished from the start.
          const uint64_t unbuilt = (end - begin) - sims.size();
          OnBatchStep on_step;
          if (progress)
            on_step = [&](const BatchStep& b) {
              if (b.running == 0) return;  // the batch's end, reported below with its episodes done
              std::lock_guard lock(progress_mutex);
              batch_steps[thread] = (unbuilt + b.finished) * horizon + b.running * static_cast<uint64_t>(b.step);
              report();
            };
          const auto metrics = run_episodes(sims, solver, seeds, on_step);
          for (size_t j = 0; j < index.size(); ++j) records[index[j]].metrics = metrics[j];
        }
        done.fetch_add(end - begin);
        std::lock_guard lock(progress_mutex);
        for (size_t k = begin; k < end; ++k) finished[k] = 1;
        hand_over(false);
        finished_episodes += end - begin;
        batch_steps[thread] = 0;
        report();
      }
    } catch (...) {
      std::lock_guard lock(progress_mutex);
      if (!failure) failure = std::current_exception();
      next.store(tasks.size());
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, std::ref(*solvers[t]), static_cast<size_t>(t));
  worker(*solvers[0], 0);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  if (stopped && done < tasks.size()) {
    hand_over(true);  // nothing finished is lost: the caller keeps it and can resume the rest
    throw Interrupted();
  }
  return records;
}

std::vector<EpisodeRecord> run_eval(const EvalConfig& config, const Progress& progress) {
  std::vector<EpisodeTask> tasks = expand_tasks(config);
  if (config.skip) std::erase_if(tasks, config.skip);
  return run_tasks(config, tasks, progress);
}

std::vector<TableRow> aggregate(const std::vector<EpisodeRecord>& records) {
  struct Acc {
    std::vector<double> csr, isr, soc, makespan, wall;
    int skipped = 0;
  };
  std::map<std::tuple<std::string, std::string, int>, Acc> groups;
  for (const auto& r : records) {
    Acc& a = groups[{r.solver, r.instance_scheme, r.agents}];
    if (!r.error.empty()) {
      ++a.skipped;
      continue;
    }
    a.csr.push_back(r.metrics.csr);
    a.isr.push_back(r.metrics.isr);
    a.soc.push_back(static_cast<double>(r.metrics.soc));
    a.makespan.push_back(r.metrics.makespan);
    a.wall.push_back(r.metrics.wall_ms);
  }
  std::vector<TableRow> rows;
  for (const auto& [key, a] : groups) {
    TableRow row;
    row.solver = std::get<0>(key);
    row.instance_scheme = std::get<1>(key);
    row.agents = std::get<2>(key);
    row.episodes = static_cast<int>(a.csr.size());
    row.skipped = a.skipped;
    row.csr = summarize(a.csr);
    row.isr = summarize(a.isr);
    row.soc = summarize(a.soc);
    row.makespan = summarize(a.makespan);
    row.wall_ms = summarize(a.wall);
    rows.push_back(row);
  }
  return rows;
}

std::string format_table(const std::vector<TableRow>& rows) {
  const auto pm = [](const Summary& s, const char* format) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, s.mean, s.ci95);
    return std::string(buf);
  };
  std::vector<std::vector<std::string>> cells = {{"solver", "agents", "episodes", "CSR", "ISR", "SoC", "makespan"}};
  for (const auto& r : rows) {
    // Rows of another instance scheme say so, so that they are not read as
    // the same episodes.
    const std::string solver = r.instance_scheme == kInstanceScheme ? r.solver : r.solver + " [" + r.instance_scheme + "]";
    cells.push_back({solver, std::to_string(r.agents), std::to_string(r.episodes), pm(r.csr, "%.3f ± %.3f"),
                     pm(r.isr, "%.3f ± %.3f"), pm(r.soc, "%.1f ± %.1f"), pm(r.makespan, "%.1f ± %.1f")});
    if (r.skipped) cells.back().push_back("(" + std::to_string(r.skipped) + " skipped: instance not buildable)");
  }
  return format_text_table(cells, "lrrrrrrl");
}

}  // namespace mapfw::eval
