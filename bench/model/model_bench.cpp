// The inference engine's throughput (agent decisions per second) for the Fast
// path, the Slow(2) cycle and whole Slow(2) policy steps, and its FLOP/s against plain Eigen matrix
// products of exactly the same shapes, split over the same threads, in the same
// run (docs/model.md, "Performance").
//   build/bench/model/model_bench                      # small, batch 256, both cores
//   MAPFW_BENCH_BATCH=64 MAPFW_BENCH_CONFIG=tiny build/bench/model/model_bench
//   MAPFW_BENCH_CONFIG=gpt-85m build/bench/model/model_bench   # MAPF-GPT's shapes (fast-only): gpt-2m, gpt-6m, gpt-85m
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/model/policies.hpp"
#include "bench_config.hpp"
#include "bench_summary.hpp"

using namespace mapfw::model;

namespace {

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

struct Setup {
  ModelConfig config = mapfw::bench::bench_config();
  int batch = env_int("MAPFW_BENCH_BATCH", 256);
  int threads = env_int("MAPFW_BENCH_THREADS", std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  int tile = 1;  // the engine's: one observation per tile
  std::shared_ptr<Engine> engine;
  std::vector<uint8_t> tokens;
  std::vector<float> sre, actions, world;
  Setup() {
    engine = std::make_shared<Engine>(std::make_shared<const Weights>(random_weights(config, 1)),
                                      EngineOptions{.threads = threads});
    tokens.resize(static_cast<size_t>(batch) * 256);
    for (size_t i = 0; i < tokens.size(); ++i) tokens[i] = static_cast<uint8_t>((i * 7919 + i / 256) % 67);
    sre.assign(tokens.size() * 3, 0.5f);
    actions.resize(static_cast<size_t>(batch) * 5);
    world.resize(tokens.size() * config.vocab);
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

// CPU seconds of the whole process (every thread): on a shared machine the
// wall-clock rates depend on the other load, the rates per CPU second much less.
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void report(benchmark::State& state, double decisions, double flops, double cpu_seconds) {
  state.counters["decisions/s"] = benchmark::Counter(decisions, benchmark::Counter::kIsRate);
  state.counters["GFLOP/s"] = benchmark::Counter(flops / 1e9, benchmark::Counter::kIsRate);
  state.counters["decisions/cpu-s"] = decisions / cpu_seconds;
  state.counters["GFLOP/cpu-s"] = flops / 1e9 / cpu_seconds;
}

void BM_EngineFast(benchmark::State& state) {
  Setup& s = setup();
  s.engine->fast(s.tokens, s.actions);  // warm-up
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) s.engine->fast(s.tokens, s.actions);
  const double n = static_cast<double>(state.iterations()) * s.batch;
  report(state, n, n * Engine::fast_flops(s.config), process_cpu_seconds() - cpu0);
}

// Slow(2)'s cycle of three steps: two joint fast+world passes, one fast pass.
void BM_EngineSlow2Cycle(benchmark::State& state) {
  Setup& s = setup();
  if (!s.config.world) return state.SkipWithError("a fast-only model has no world head");
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    s.engine->hybrid(s.tokens, s.sre, s.actions, s.world);
    s.engine->hybrid(s.tokens, s.sre, s.actions, s.world);
    s.engine->fast(s.tokens, s.actions);
  }
  const double n = static_cast<double>(state.iterations()) * s.batch;
  const double flops = 2 * (Engine::fast_flops(s.config) + Engine::world_flops(s.config)) + Engine::fast_flops(s.config);
  report(state, 3 * n, n * flops, process_cpu_seconds() - cpu0);
}

// The fast path's matrix products alone, same shapes, same tiles, same threads:
// what Eigen's GEMM does with no norms, softmax, GELU or copies in between.
void BM_PlainGemmFastShapes(benchmark::State& state) {
  Setup& s = setup();
  const ModelConfig& c = s.config;
  const int L = c.seq_len, d = c.d_model, f = c.mlp_width(), tile = s.tile;
  const int hb = c.backbone_heads, hd = d / hb;
  struct Space {
    RowMat x, qkv, att, hidden, scores, w_qkv, w_proj, w_fc, w_fc_proj, x_out, q_out, hidden_out, head;
  };
  std::vector<Space> spaces(s.threads);
  for (Space& sp : spaces) {
    const int n = tile * L;
    sp.x = RowMat::Random(n, d);
    sp.qkv = RowMat::Random(n, 3 * d);
    sp.att = RowMat::Random(n, d);
    sp.hidden = RowMat::Random(n, f);
    sp.scores = RowMat::Random(L, L);
    sp.w_qkv = RowMat::Random(3 * d, d);
    sp.w_proj = RowMat::Random(d, d);
    sp.w_fc = RowMat::Random(f, d);
    sp.w_fc_proj = RowMat::Random(d, f);
    sp.x_out = RowMat::Random(tile, d);
    sp.q_out = RowMat::Random(tile, d);
    sp.hidden_out = RowMat::Random(tile, f);
    sp.head = RowMat::Random(5, d);
  }
  auto run_tile = [&](Space& sp, int seqs) {
    const int n = seqs * L;
    auto x = sp.x.topRows(n);
    auto qkv = sp.qkv.topRows(n);
    auto att = sp.att.topRows(n);
    auto hidden = sp.hidden.topRows(n);
    for (int layer = 0; layer + 1 < c.backbone_layers; ++layer) {
      qkv.noalias() = x * sp.w_qkv.transpose();
      for (int q = 0; q < seqs; ++q)
        for (int h = 0; h < hb; ++h) {
          sp.scores.noalias() = qkv.block(q * L, h * hd, L, hd) * qkv.block(q * L, d + h * hd, L, hd).transpose();
          att.block(q * L, h * hd, L, hd).noalias() = sp.scores * qkv.block(q * L, 2 * d + h * hd, L, hd);
        }
      x.noalias() += att * sp.w_proj.transpose();
      hidden.noalias() = x * sp.w_fc.transpose();
      x.noalias() += hidden * sp.w_fc_proj.transpose();
    }
    qkv.rightCols(2 * d).noalias() = x * sp.w_qkv.bottomRows(2 * d).transpose();
    auto x_out = sp.x_out.topRows(seqs);
    auto q_out = sp.q_out.topRows(seqs);
    q_out.noalias() = x_out * sp.w_qkv.topRows(d).transpose();
    for (int q = 0; q < seqs; ++q)
      for (int h = 0; h < hb; ++h) {
        sp.scores.topRows(1).noalias() = q_out.row(q).segment(h * hd, hd) * qkv.block(q * L, d + h * hd, L, hd).transpose();
        x_out.row(q).segment(h * hd, hd).noalias() = sp.scores.topRows(1) * qkv.block(q * L, 2 * d + h * hd, L, hd);
      }
    x_out.noalias() += q_out * sp.w_proj.transpose();
    auto hidden_out = sp.hidden_out.topRows(seqs);
    hidden_out.noalias() = x_out * sp.w_fc.transpose();
    x_out.noalias() += hidden_out * sp.w_fc_proj.transpose();
    RowMat logits = x_out * sp.head.transpose();
    benchmark::DoNotOptimize(logits.data());
  };
  // The engine's split: at least one tile per thread, each at most `tile` long.
  const int tiles = std::max(std::min(s.batch, s.threads), (s.batch + tile - 1) / tile);
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    std::vector<std::thread> pool;
    for (int t = 0; t < s.threads; ++t)
      pool.emplace_back([&, t] {
        for (int i = t; i < tiles; i += s.threads) {
          const int first = s.batch * i / tiles, last = s.batch * (i + 1) / tiles;
          run_tile(spaces[t], last - first);
        }
      });
    for (auto& th : pool) th.join();
  }
  const double n = static_cast<double>(state.iterations()) * s.batch;
  report(state, n, n * Engine::fast_flops(c), process_cpu_seconds() - cpu0);
}

// Whole policy steps on real episodes: 8 random maps x 32 agents (256 agents in
// one batch), Slow(2), observation encoding and simulator included. One
// iteration = one simulator step of all 8 episodes; episodes are restarted when done.
void BM_PolicySlow2Steps(benchmark::State& state) {
  Setup& s = setup();
  if (!s.config.world) return state.SkipWithError("a fast-only model has no world head");
  const auto maps = mapfw::generate_family("random", 8, 0);
  const int agents = s.batch / static_cast<int>(maps.size());
  std::vector<mapfw::Simulator> sims;
  std::vector<uint64_t> seeds;
  for (size_t i = 0; i < maps.size(); ++i) {
    sims.emplace_back(maps[i].grid, mapfw::make_instance(maps[i], agents, i), mapfw::SimConfig{});
    seeds.push_back(i);
  }
  std::vector<const mapfw::Simulator*> views;
  for (auto& sim : sims) views.push_back(&sim);
  std::vector<int> slots(sims.size());
  for (size_t i = 0; i < slots.size(); ++i) slots[i] = static_cast<int>(i);
  std::vector<std::vector<mapfw::Action>> actions(sims.size());
  auto policy = make_model_batch_policy("slow:2", s.engine);
  policy->reset(views, seeds);
  double decisions = 0;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    policy->act(views, slots, actions);
    for (size_t i = 0; i < sims.size(); ++i) {
      sims[i].step(actions[i]);
      decisions += sims[i].num_agents();
    }
    bool restart = false;
    for (auto& sim : sims) restart = restart || sim.done();
    if (restart) {
      state.PauseTiming();
      for (size_t i = 0; i < sims.size(); ++i) sims[i] = mapfw::Simulator(maps[i].grid, sims[i].instance(), mapfw::SimConfig{});
      policy->reset(views, seeds);
      state.ResumeTiming();
    }
  }
  const double flops_per_decision =
      (2 * (Engine::fast_flops(s.config) + Engine::world_flops(s.config)) + Engine::fast_flops(s.config)) / 3;
  report(state, decisions, decisions * flops_per_decision, process_cpu_seconds() - cpu0);
}

// The ratios after the table.
void print_summary(const mapfw::bench::BenchResults& r) {
  using mapfw::bench::ratio;
  const Setup& s = setup();
  std::printf("\nconfig %s, batch %d, %d threads, tile %d\n", s.config.describe().c_str(), s.batch, s.threads, s.tile);
  const double fast = r.counter("BM_EngineFast", "decisions/s"), slow = r.counter("BM_EngineSlow2Cycle", "decisions/s");
  const double fast_gf = r.counter("BM_EngineFast", "GFLOP/s"), gemm_gf = r.counter("BM_PlainGemmFastShapes", "GFLOP/s");
  std::printf("engine fast path:  %8.1f decisions/s  %7.1f GFLOP/s\n", fast, fast_gf);
  if (s.config.world) {
    std::printf("engine Slow(2):    %8.1f decisions/s\n", slow);
    std::printf("policy Slow(2) on 8 episodes (encoder + simulator included): %.1f decisions/s\n",
                r.counter("BM_PolicySlow2Steps", "decisions/s"));
  }
  std::printf("plain Eigen GEMM, same shapes: %7.1f GFLOP/s -> engine reaches %.0f %% of it\n", gemm_gf,
              100.0 * ratio(fast_gf, gemm_gf));
  // The same per CPU second of the process (robust to other load on the machine).
  const double cfast = r.counter("BM_EngineFast", "decisions/cpu-s"),
               cslow = r.counter("BM_EngineSlow2Cycle", "decisions/cpu-s");
  const double cfast_gf = r.counter("BM_EngineFast", "GFLOP/cpu-s"),
               cgemm_gf = r.counter("BM_PlainGemmFastShapes", "GFLOP/cpu-s");
  std::printf("per CPU second: fast %.1f decisions, Slow(2) %.1f decisions; engine %.1f GFLOP vs plain GEMM %.1f GFLOP"
              " -> %.0f %%\n",
              cfast, cslow, cfast_gf, cgemm_gf, 100.0 * ratio(cfast_gf, cgemm_gf));
}

}  // namespace

BENCHMARK(BM_EngineFast)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_EngineSlow2Cycle)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_PolicySlow2Steps)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_PlainGemmFastShapes)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

int main(int argc, char** argv) { return mapfw::bench::run_benchmarks(argc, argv, print_summary); }
