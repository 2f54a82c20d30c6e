// Seeded instance sampling (POGEMA's draws: numpy shuffle + placing walk) for
// 10,000 agents on a 256x256 city map, against two baselines in the same run:
// one full BFS of the map (what any solver pays per goal, many times over) and
// the old xoshiro256** shuffle of the same free cells (the draw it replaced).
//   build/bench/core/instance_bench
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/rng.hpp"
#include "bench_summary.hpp"

namespace {

using namespace mapfw;

constexpr int kAgents = 10000;

const Grid& city256() {
  static const Grid g = [] {
    const std::string path = std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai_street/Berlin_1_256.map";
    if (std::filesystem::exists(path)) return read_movingai_map(path);
    return generate_random_map({.min_side = 256, .max_side = 256, .min_density = 0.2, .max_density = 0.2}, 0).grid;
  }();
  return g;
}

void BM_SampleInstance(benchmark::State& state) {
  const Grid& g = city256();
  g.components();  // computed once per map and cached, like in an evaluation
  uint64_t seed = 0;
  for (auto _ : state) {
    const Instance inst = sample_instance(g, kAgents, seed++);
    benchmark::DoNotOptimize(inst.starts.data());
  }
}
BENCHMARK(BM_SampleInstance)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_MapBfs_Baseline(benchmark::State& state) {
  auto grid = std::make_shared<const Grid>(city256());
  CellId goal = 0;
  while (!grid->is_free(goal)) ++goal;
  for (auto _ : state) {
    DistanceTable t(grid, goal);
    t.complete();
    benchmark::DoNotOptimize(t.get(goal));
  }
}
BENCHMARK(BM_MapBfs_Baseline)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_XoshiroShuffle_Baseline(benchmark::State& state) {
  const Grid& g = city256();
  std::vector<CellId> free;
  for (CellId v = 0; v < g.size(); ++v)
    if (g.is_free(v)) free.push_back(v);
  uint64_t seed = 0;
  for (auto _ : state) {
    std::vector<CellId> cells = free;
    Rng(seed++).shuffle(cells);
    benchmark::DoNotOptimize(cells.data());
  }
}
BENCHMARK(BM_XoshiroShuffle_Baseline)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// The per-call times and the ratios after the table.
void print_summary(const mapfw::bench::BenchResults& r) {
  const double sample = r.time("BM_SampleInstance"), bfs = r.time("BM_MapBfs_Baseline"),
               old = r.time("BM_XoshiroShuffle_Baseline");
  const Grid& g = city256();
  std::printf("\n%d agents on %dx%d (%d free cells): sample_instance %.3f ms\n", kAgents, g.rows(), g.cols(),
              g.free_count(), sample);
  std::printf("  one full BFS of the map: %.3f ms -> sampling costs %.2f BFS\n", bfs, mapfw::bench::ratio(sample, bfs));
  std::printf("  old xoshiro256** shuffle of the free cells: %.3f ms -> sampling is %.2fx that\n", old,
              mapfw::bench::ratio(sample, old));
}

}  // namespace

int main(int argc, char** argv) { return mapfw::bench::run_benchmarks(argc, argv, print_summary); }
