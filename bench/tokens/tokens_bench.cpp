// Tokenizer throughput (target: >= 200,000 observations per core-second
// on a 64x64 city crop with 256 agents), against a naive encoder in the same
// run: the same observation built from two fresh full-map BFS per observer
// (goal field and observer field, no shared tables, no incremental state),
// which is what an encoder without lazy cached tables pays. The 256x256 case
// shows the scaling with 2048 agents (no all-pairs tables anywhere).
//   build/bench/tokens/tokens_bench
// The encoder figure is `obs_per_s` (per CPU second, one thread); the ratio is
// encoder obs_per_s / naive obs_per_s of the same map.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <queue>

#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/tokens/encoder.hpp"

namespace {

using namespace mapfw;
using namespace mapfw::tokens;

const Grid& city256() {
  static const Grid g = read_movingai_map(std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai_street/Berlin_1_256.map");
  return g;
}
// The top-left 64x64 crop (crop _00 of the MovingAI suite's scheme).
const Grid& city64() {
  static const Grid g = [] {
    const Grid& big = city256();
    std::vector<uint8_t> free;
    for (int r = 0; r < 64; ++r)
      for (int c = 0; c < 64; ++c) free.push_back(big.is_free(r, c) ? 1 : 0);
    return Grid(64, 64, std::move(free));
  }();
  return g;
}

// A recorded episode of random joint actions: positions and executed actions per step.
struct Recording {
  Instance inst;
  std::vector<std::vector<CellId>> positions;
  std::vector<std::vector<Action>> executed;
};
Recording record(const Grid& g, int agents, int steps) {
  Recording rec{sample_instance(g, agents, 0), {}, {}};
  Simulator sim(g, rec.inst, SimConfig{OnTarget::Nothing, steps});
  Rng rng(1);
  std::vector<Action> a(agents);
  for (int t = 0; t < steps; ++t) {
    for (auto& x : a) x = static_cast<Action>(rng.below(5));
    rec.executed.push_back(sim.step(a));
    rec.positions.push_back(sim.positions());
  }
  return rec;
}

void encoder_bench(benchmark::State& state, const Grid& g, int agents) {
  const Recording rec = record(g, agents, 64);
  ObservationEncoder enc(g);
  std::vector<uint8_t> out(static_cast<size_t>(agents) * kSeqLen);
  enc.reset(rec.inst.starts, rec.inst.goals);
  enc.encode_all(out);  // the goals' tables exist from here on (shared cache), as in a long run
  size_t t = 0;
  for (auto _ : state) {
    if (t == rec.positions.size()) {
      enc.reset(rec.inst.starts, rec.inst.goals);
      t = 0;
    } else {
      enc.step(rec.positions[t], rec.executed[t]);
      ++t;
    }
    enc.encode_all(out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * agents);
  state.counters["obs_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()) * agents, benchmark::Counter::kIsRate);
}

// Baseline: the same tokens, from scratch per observation.
std::vector<int> full_bfs(const Grid& g, CellId from) {
  std::vector<int> d(g.size(), -1);
  std::queue<CellId> q;
  d[from] = 0;
  q.push(from);
  while (!q.empty()) {
    const CellId v = q.front();
    q.pop();
    for (Action a = kUp; a <= kRight; ++a) {
      const CellId u = g.move(v, a);
      if (u != kNoCell && d[u] < 0) d[u] = d[v] + 1, q.push(u);
    }
  }
  return d;
}
void naive_encode(const Grid& g, const std::vector<CellId>& pos, const std::vector<CellId>& goals, int i,
                  Observation& out) {
  const auto to_goal = full_bfs(g, goals[i]);
  const Cell c0 = g.cell(pos[i]);
  for (int dr = -5; dr <= 5; ++dr)
    for (int dc = -5; dc <= 5; ++dc) {
      const int r = c0.row + dr, c = c0.col + dc;
      const int d = g.is_free(r, c) ? to_goal[g.id(r, c)] : -1;
      const int v = d - to_goal[pos[i]];
      out[window_pos(dr, dc)] = d < 0 ? kTokBlocked : v > 20 ? kTokAbove : v < -20 ? kTokBelow : value_token(v);
    }
  const auto from_self = full_bfs(g, pos[i]);
  std::vector<std::pair<int, int>> cand;
  for (int j = 0; j < static_cast<int>(pos.size()); ++j) {
    const Cell cj = g.cell(pos[j]);
    if (std::abs(cj.row - c0.row) <= 5 && std::abs(cj.col - c0.col) <= 5 && from_self[pos[j]] >= 0)
      cand.emplace_back(from_self[pos[j]], j);
  }
  std::sort(cand.begin(), cand.end());
  for (int k = 0; k < kMaxAgents; ++k) {
    const int j = k < static_cast<int>(cand.size()) ? cand[k].second : -1;
    out[block_pos(k, 0)] = j < 0 ? kTokPad : value_token(g.cell(pos[j]).row - c0.row);
  }
}
void naive_bench(benchmark::State& state, const Grid& g, int agents) {
  const Recording rec = record(g, agents, 64);
  Observation out;
  size_t t = 0;
  int i = 0;
  for (auto _ : state) {
    naive_encode(g, rec.positions[t], rec.inst.goals, i, out);
    benchmark::DoNotOptimize(out.data());
    if (++i == agents) i = 0, t = (t + 1) % rec.positions.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["obs_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Encoder_City64_256Agents(benchmark::State& s) { encoder_bench(s, city64(), 256); }
void BM_Naive_City64_256Agents(benchmark::State& s) { naive_bench(s, city64(), 256); }
void BM_Encoder_City256_2048Agents(benchmark::State& s) { encoder_bench(s, city256(), 2048); }
void BM_Naive_City256_2048Agents(benchmark::State& s) { naive_bench(s, city256(), 2048); }
BENCHMARK(BM_Encoder_City64_256Agents);
BENCHMARK(BM_Naive_City64_256Agents);
BENCHMARK(BM_Encoder_City256_2048Agents);
BENCHMARK(BM_Naive_City256_2048Agents);

}  // namespace

BENCHMARK_MAIN();
