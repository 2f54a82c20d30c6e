// Core throughput: simulator agent-steps per second on
// random-64-64-10 with 1000 agents and random joint actions, against the
// literal POGEMA procedure (tests/core/pogema_reference.hpp) in the same run;
// full BFS cells per second on den520d, against a textbook std::queue BFS.
//   build/bench/core/core_bench
#include <benchmark/benchmark.h>

#include <filesystem>
#include <queue>

#include "core/pogema_reference.hpp"
#include "mapfw/core/distance.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/core/simulator.hpp"

namespace {

using namespace mapfw;

Grid load_or_generate(const char* name, int side) {
  const std::string path = std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai/" + name;
  if (std::filesystem::exists(path)) return read_movingai_map(path);
  return generate_random_map({.min_side = side, .max_side = side, .min_density = 0.1, .max_density = 0.1}, 0).grid;
}

const Grid& random64() {
  static const Grid g = load_or_generate("random-64-64-10.map", 64);
  return g;
}

std::vector<std::vector<Action>> random_actions(int agents, int steps) {
  Rng rng(1);
  std::vector<std::vector<Action>> out(steps, std::vector<Action>(agents));
  for (auto& s : out)
    for (auto& a : s) a = static_cast<Action>(rng.below(kNumActions));
  return out;
}

void BM_SimulatorStep(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(0));
  const Instance inst = sample_instance(random64(), agents, 0);
  const auto actions = random_actions(agents, 256);
  Simulator sim(random64(), inst, {OnTarget::Nothing, 1 << 30});
  size_t k = 0;
  for (auto _ : state) {
    sim.step(actions[k++ % actions.size()]);
    benchmark::DoNotOptimize(sim.positions().data());
  }
  state.counters["agent_steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * agents, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulatorStep)->Arg(1000);

void BM_PogemaLiteralStep_Baseline(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(0));
  const Instance inst = sample_instance(random64(), agents, 0);
  const auto actions = random_actions(agents, 256);
  std::vector<CellId> pos = inst.starts;
  size_t k = 0;
  for (auto _ : state) {
    pos = test::pogema_soft_step(random64(), pos, actions[k++ % actions.size()]);
    benchmark::DoNotOptimize(pos.data());
  }
  state.counters["agent_steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * agents, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PogemaLiteralStep_Baseline)->Arg(1000);

const Grid& den520d() {
  static const Grid g = load_or_generate("den520d.map", 256);
  return g;
}

CellId first_free(const Grid& g) {
  CellId v = 0;
  while (!g.is_free(v)) ++v;
  return v;
}

void BM_DistanceTableFullBfs(benchmark::State& state) {
  auto grid = std::make_shared<const Grid>(den520d());
  const CellId goal = first_free(*grid);
  for (auto _ : state) {
    DistanceTable t(grid, goal);
    t.complete();
    benchmark::DoNotOptimize(t.get(goal));
  }
  state.counters["cells/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * grid->size(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DistanceTableFullBfs)->Unit(benchmark::kMicrosecond);

void BM_TextbookBfs_Baseline(benchmark::State& state) {
  const Grid& g = den520d();
  const CellId goal = first_free(g);
  for (auto _ : state) {
    std::vector<int> dist(g.size(), -1);
    std::queue<Cell> q;
    q.push(g.cell(goal));
    dist[goal] = 0;
    while (!q.empty()) {
      const Cell c = q.front();
      q.pop();
      for (int a = 1; a < kNumActions; ++a) {
        const int r = c.row + kActionDRow[a], col = c.col + kActionDCol[a];
        if (!g.is_free(r, col) || dist[g.id(r, col)] >= 0) continue;
        dist[g.id(r, col)] = dist[g.id(c)] + 1;
        q.push({r, col});
      }
    }
    benchmark::DoNotOptimize(dist.data());
  }
  state.counters["cells/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * g.size(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TextbookBfs_Baseline)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
