// Solver micro-benchmarks. Each figure comes with its baseline from the same
// run: LaCAM* first solution with lazy distance tables against the same search
// after completing every table up front (what lacam3 does), and PIBT steps.
//   build/bench/solvers/solvers_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/scen_io.hpp"
#include "mapfw/solvers/solvers.hpp"

namespace {

struct Problem {
  mapfw::Grid grid;
  mapfw::Instance inst;
};

Problem load(const std::string& map, int agents) {
  const std::string dir = std::string(MAPFW_SHARED_DIR) + "/data/maps/";
  Problem p{mapfw::read_movingai_map(dir + map), {}};
  p.inst = mapfw::sample_instance(p.grid, agents, 0);
  return p;
}

void first_solution(benchmark::State& state, const std::string& map, bool eager) {
  const Problem p = load(map, static_cast<int>(state.range(0)));
  mapfw::solvers::SolveOptions opt;
  opt.time_limit_ms = 60000;
  opt.anytime = false;
  for (auto _ : state) {
    // Each iteration starts cold: a new cache, its tables completed first when eager.
    std::shared_ptr<mapfw::DistanceCache> cache;
    if (eager) {
      cache = std::make_shared<mapfw::DistanceCache>(p.grid);
      for (mapfw::CellId g : p.inst.goals) cache->table(g).complete();
    }
    const auto r = mapfw::solvers::solve_lacam(p.grid, p.inst, opt, cache);
    if (!r.solved()) state.SkipWithError("not solved");
    state.counters["soc"] = static_cast<double>(r.cost.soc);
  }
}

void pibt_solve(benchmark::State& state, const std::string& map) {
  const Problem p = load(map, static_cast<int>(state.range(0)));
  mapfw::solvers::SolveOptions opt;
  opt.time_limit_ms = 60000;
  long steps = 0;
  for (auto _ : state) {
    const auto r = mapfw::solvers::solve_pibt(p.grid, p.inst, opt);
    steps += r.iterations;
  }
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(first_solution, den520d_lazy, "movingai/den520d.map", false)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(first_solution, den520d_eager_baseline, "movingai/den520d.map", true)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(first_solution, random32_lazy, "movingai/random-32-32-10.map", false)->Arg(400)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(first_solution, random32_eager_baseline, "movingai/random-32-32-10.map", true)->Arg(400)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(pibt_solve, random32, "movingai/random-32-32-10.map")->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
