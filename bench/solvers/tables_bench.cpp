// Distance-table layout, the cost that dominates LaCAM*'s first solution for
// many agents on big maps. Each figure has its baseline in the same run: the
// previous layout (one calloc per goal, indexed by grid cell, BFS through
// Grid::move; its storage and BFS loop written out here, without the locking
// and laziness both share), against core's DistanceCache (free
// cells numbered densely tile by tile, tables carved from a huge-page arena).
//   build/bench/solvers/tables_bench
// Both run the same work: all tables of N goals to the end (the BFS share of a
// first solution), then PIBT-like reads (an agent's cell and its neighbours in
// its own table, agents in random order: the cache misses of PibtStep).
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <array>
#include <cstdlib>
#include <map>
#include <memory>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/rng.hpp"

namespace {

using namespace mapfw;

const Grid& map_named(const std::string& name) {
  static std::map<std::string, Grid> grids;
  auto it = grids.find(name);
  if (it == grids.end()) {
    it = grids.emplace(name, read_movingai_map(std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai/" + name)).first;
  }
  return it->second;
}

// The previous DistanceTable storage and BFS, for the baseline.
struct GridIndexedTable {
  uint16_t* dist;  // distance + 1 per grid cell, 0 unknown
  explicit GridIndexedTable(const Grid& g, CellId goal) : dist(static_cast<uint16_t*>(std::calloc(g.size(), 2))) {
    std::vector<CellId> queue{goal};
    dist[goal] = 1;
    for (size_t head = 0; head < queue.size(); ++head) {
      const CellId u = queue[head];
      for (int a = 1; a < kNumActions; ++a) {
        const CellId v = g.move(u, static_cast<Action>(a));
        if (v == kNoCell || dist[v] != 0) continue;
        dist[v] = static_cast<uint16_t>(dist[u] + 1);
        queue.push_back(v);
      }
    }
  }
  ~GridIndexedTable() { std::free(dist); }
  int get(CellId v) const { return dist[v] - 1; }
};

struct Work {
  Instance inst;
  std::vector<int> agents;  // read order
};

Work make_work(const Grid& g, int n) {
  Work w{sample_instance(g, n, 0), {}};
  Rng rng(3);
  for (int k = 0; k < 20 * n; ++k) w.agents.push_back(static_cast<int>(rng.below(static_cast<uint64_t>(n))));
  return w;
}

template <typename Table>
long pibt_like_reads(const Grid& g, const Work& w, const std::vector<const Table*>& tables) {
  long sum = 0;
  std::array<CellId, 4> nb;
  for (int i : w.agents) {
    const CellId v = w.inst.starts[i];
    sum += tables[i]->get(v);
    const int k = g.neighbors(v, nb);
    for (int j = 0; j < k; ++j) sum += tables[i]->get(nb[j]);
  }
  return sum;
}

// Every iteration must start on memory no earlier iteration touched, as a
// solver's first solution does (freed tables would otherwise come back warm
// from malloc's free lists): everything stays allocated until the benchmark
// ends, the iteration count is fixed, and each benchmark first hands the
// memory earlier benchmarks freed back to the kernel (malloc_trim).
constexpr int kRounds = 4;

void previous_layout_baseline(benchmark::State& state, const std::string& map) {
  const Grid& g = map_named(map);
  const Work w = make_work(g, static_cast<int>(state.range(0)));
  std::vector<std::unique_ptr<GridIndexedTable>> owned;
  malloc_trim(0);
  for (auto _ : state) {
    std::vector<const GridIndexedTable*> tables;
    for (CellId goal : w.inst.goals) tables.push_back(owned.emplace_back(std::make_unique<GridIndexedTable>(g, goal)).get());
    benchmark::DoNotOptimize(pibt_like_reads(g, w, tables));
  }
}

void dense_tiled_arena(benchmark::State& state, const std::string& map) {
  const Grid& g = map_named(map);
  const Work w = make_work(g, static_cast<int>(state.range(0)));
  std::vector<std::unique_ptr<DistanceCache>> caches;
  malloc_trim(0);
  for (auto _ : state) {
    // A new cache per iteration.
    DistanceCache& cache = *caches.emplace_back(std::make_unique<DistanceCache>(std::make_shared<const Grid>(g)));
    std::vector<const DistanceTable*> tables;
    for (CellId goal : w.inst.goals) {
      tables.push_back(&cache.table(goal));
      tables.back()->complete();
    }
    benchmark::DoNotOptimize(pibt_like_reads(g, w, tables));
  }
}

BENCHMARK_CAPTURE(previous_layout_baseline, lak303d, "lak303d.map")->Arg(1000)->Iterations(kRounds)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(dense_tiled_arena, lak303d, "lak303d.map")->Arg(1000)->Iterations(kRounds)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(previous_layout_baseline, warehouse_10_20, "warehouse-10-20-10-2-1.map")->Arg(1000)->Iterations(kRounds)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(dense_tiled_arena, warehouse_10_20, "warehouse-10-20-10-2-1.map")->Arg(1000)->Iterations(kRounds)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
