// End-to-end expert data generation (target: >= 5,000 rows per
// core-second at an expert budget whose SoC stays within 2% of the 10 s
// result). The same training-distribution instances (random and maze maps
// 17-21, 16/24/32 agents) are solved with the reference budget (10 s, the
// paper's) and with smaller ones; for each budget it prints the SoC relative
// to the reference and the rows per CPU second of the whole pipeline (LaCAM*,
// validation, replay, encoding) on one thread.
//   build/bench/tokens/expert_data_bench [instances=8] [reference_ms=10000] [budgets_ms=10,30,100,300]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mapfw/core/comma_list.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/solvers/solvers.hpp"
#include "mapfw/tokens/expert_data.hpp"

namespace {

using namespace mapfw;
using namespace mapfw::tokens;

struct Run {
  std::vector<EpisodeRows> episodes;
  double cpu_s = 0, wall_s = 0;
};

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

// Solves every instance; `threads` split the instances (each measures its own CPU time).
Run run_all(const std::vector<MapSpec>& maps, const std::vector<int>& agents, double budget_ms, int threads) {
  Run run;
  run.episodes.resize(maps.size());
  std::vector<double> cpu(threads, 0.0);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  DistanceCaches distances;  // as generate_expert_shards's threads share them
  for (int w = 0; w < threads; ++w)
    pool.emplace_back([&, w] {
      const double c0 = thread_cpu_s();
      ExpertOptions e;
      e.time_ms = budget_ms;
      for (size_t k = w; k < maps.size(); k += threads)
        run.episodes[k] = expert_episode(maps[k], agents[k], k, 128, e, distances);
      cpu[w] = thread_cpu_s() - c0;
    });
  for (auto& t : pool) t.join();
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (double c : cpu) run.cpu_s += c;
  return run;
}

// The budgets argument, "10,30,100": core's comma list, each item a number of milliseconds.
std::vector<double> parse_list(const char* s) {
  std::vector<double> out;
  for (const std::string& item : mapfw::split_comma_list(s, "budgets")) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !(v > 0))
      throw std::invalid_argument("budgets: '" + item + "' is not a positive number of milliseconds");
    out.push_back(v);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 8;
  const double reference_ms = argc > 2 ? std::atof(argv[2]) : 10000;
  std::vector<double> budgets;
  try {
    budgets = parse_list(argc > 3 ? argv[3] : "10,30,100,300");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "expert_data_bench: %s\n", e.what());
    return 2;
  }
  std::vector<MapSpec> maps;
  std::vector<int> agents;
  const int counts[3] = {16, 24, 32};
  for (int k = 0; k < n; ++k) {
    maps.push_back(k % 2 == 0 ? generate_random_map({}, 1000 + k) : generate_maze({}, 1000 + k));
    agents.push_back(counts[(k / 2) % 3]);
  }
  std::printf("%d instances (random and mazes 17-21, 16/24/32 agents); reference budget %.0f ms on 2 threads\n", n,
              reference_ms);
  const Run ref = run_all(maps, agents, reference_ms, 2);
  long ref_soc = 0;
  size_t ref_rows = 0;
  for (const auto& e : ref.episodes) {
    if (!e.ok()) std::printf("reference: %s: %s\n", e.episode.instance.c_str(), e.status.c_str());
    ref_soc += e.episode.soc;
    ref_rows += e.rows.size();
  }
  std::printf("%10s %8s %10s %10s %12s %12s\n", "budget_ms", "solved", "SoC", "SoC/ref", "rows/cpu_s", "rows/wall_s");
  std::printf("%10.0f %8s %10ld %10.4f %12.0f %12.0f   (reference)\n", reference_ms, "-", ref_soc, 1.0,
              ref_rows / ref.cpu_s, ref_rows / ref.wall_s / 2);
  for (double b : budgets) {
    const Run r = run_all(maps, agents, b, 1);
    long soc = 0;
    size_t rows = 0, solved = 0;
    for (size_t k = 0; k < r.episodes.size(); ++k) {
      // An instance unsolved at this budget costs its reference SoC twice: it cannot look good.
      soc += r.episodes[k].ok() ? r.episodes[k].episode.soc : 2 * ref.episodes[k].episode.soc;
      rows += r.episodes[k].rows.size();
      solved += r.episodes[k].ok();
    }
    std::printf("%10.0f %5zu/%-2d %10ld %10.4f %12.0f %12.0f\n", b, solved, n, soc,
                static_cast<double>(soc) / ref_soc, rows / r.cpu_s, rows / r.wall_s);
  }
  // Our own share: validation, replay and encoding of the same instances' plans, the expert excluded.
  size_t rows = 0;
  double cpu = 0;
  for (int k = 0; k < n; ++k) {
    const Instance inst = make_instance(maps[k], agents[k], k);
    solvers::SolveOptions o;
    o.time_limit_ms = 100;
    o.seed = k;
    const solvers::SolveResult plan = solvers::solve_lacam(maps[k].grid, inst, o);
    if (!plan.solved()) continue;
    const double c0 = thread_cpu_s();
    const EpisodeRows ep = rows_from_plan(maps[k].grid, inst, plan.solution, 128, {});
    cpu += thread_cpu_s() - c0;
    rows += ep.rows.size();
  }
  std::printf("pipeline without the expert (validate + replay + encode): %.0f rows per CPU second\n", rows / cpu);
  return 0;
}
