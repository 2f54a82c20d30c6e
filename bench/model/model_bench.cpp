// The inference engine's throughput (agent decisions per second) for the Fast
// path, the Slow(2) cycle and whole Slow(2) policy steps, and its FLOP/s against plain Eigen matrix
// products of exactly the same shapes, split over the same threads, in the same
// run (docs/model.md, "Performance").
//   build/bench/model/model_bench                      # small, batch 256, both cores
//   MAPFW_BENCH_BATCH=64 MAPFW_BENCH_CONFIG=tiny build/bench/model/model_bench
//   MAPFW_BENCH_CONFIG=gpt-85m build/bench/model/model_bench   # MAPF-GPT's shapes (fast-only): gpt-2m, gpt-6m, gpt-85m
// The fast path and the Slow(2) cycle run in fp32, bf16 and int8 (/0, /1, /2), on
// the same weights in the same run: the summary gives bf16 and int8 per CPU second
// as ratios to fp32 (docs/model.md, "Precision").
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
  std::shared_ptr<Engine> engine;  // fp32
  std::shared_ptr<Engine> by_precision[3];  // fp32, bf16, int8 on the same weights
  std::vector<uint8_t> tokens;
  std::vector<float> sre, actions, world;
  Setup() {
    const auto weights = std::make_shared<const Weights>(random_weights(config, 1));
    for (Precision p : {Precision::Fp32, Precision::Bf16, Precision::Int8})
      by_precision[static_cast<int>(p)] = std::make_shared<Engine>(weights, EngineOptions{.threads = threads, .precision = p});
    engine = by_precision[0];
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

// Arg: the precision (0 fp32, 1 bf16, 2 int8).
Engine& engine_of(benchmark::State& state) {
  Engine& e = *setup().by_precision[state.range(0)];
  state.SetLabel(precision_name(e.precision()));
  return e;
}

void BM_EngineFast(benchmark::State& state) {
  Setup& s = setup();
  Engine& engine = engine_of(state);
  engine.fast(s.tokens, s.actions);  // warm-up
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) engine.fast(s.tokens, s.actions);
  const double n = static_cast<double>(state.iterations()) * s.batch;
  report(state, n, n * Engine::fast_flops(s.config), process_cpu_seconds() - cpu0);
}

// Slow(2)'s cycle of three steps: two joint fast+world passes, one fast pass.
void BM_EngineSlow2Cycle(benchmark::State& state) {
  Setup& s = setup();
  if (!s.config.world) return state.SkipWithError("a fast-only model has no world head");
  Engine& engine = engine_of(state);
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    engine.hybrid(s.tokens, s.sre, s.actions, s.world);
    engine.hybrid(s.tokens, s.sre, s.actions, s.world);
    engine.fast(s.tokens, s.actions);
  }
  const double n = static_cast<double>(state.iterations()) * s.batch;
  const double flops = 2 * (Engine::fast_flops(s.config) + Engine::world_flops(s.config)) + Engine::fast_flops(s.config);
  report(state, 3 * n, n * flops, process_cpu_seconds() - cpu0);
}

// The fast path's matrix products alone, same shapes, same threads, one
// observation at a time like the engine: what Eigen's GEMM does with no norms,
// softmax, GELU or copies in between.
void BM_PlainGemmFastShapes(benchmark::State& state) {
  Setup& s = setup();
  const ModelConfig& c = s.config;
  const int L = c.seq_len, d = c.d_model, f = c.mlp_width();
  const int hb = c.backbone_heads, hd = d / hb;
  struct Space {
    RowMat x, qkv, att, hidden, scores, w_qkv, w_proj, w_fc, w_fc_proj, x_out, q_out, hidden_out, head;
  };
  std::vector<Space> spaces(s.threads);
  for (Space& sp : spaces) {
    sp.x = RowMat::Random(L, d);
    sp.qkv = RowMat::Random(L, 3 * d);
    sp.att = RowMat::Random(L, d);
    sp.hidden = RowMat::Random(L, f);
    sp.scores = RowMat::Random(L, L);
    sp.w_qkv = RowMat::Random(3 * d, d);
    sp.w_proj = RowMat::Random(d, d);
    sp.w_fc = RowMat::Random(f, d);
    sp.w_fc_proj = RowMat::Random(d, f);
    sp.x_out = RowMat::Random(1, d);
    sp.q_out = RowMat::Random(1, d);
    sp.hidden_out = RowMat::Random(1, f);
    sp.head = RowMat::Random(5, d);
  }
  auto run_one = [&](Space& sp) {
    for (int layer = 0; layer + 1 < c.backbone_layers; ++layer) {
      sp.qkv.noalias() = sp.x * sp.w_qkv.transpose();
      for (int h = 0; h < hb; ++h) {
        sp.scores.noalias() = sp.qkv.block(0, h * hd, L, hd) * sp.qkv.block(0, d + h * hd, L, hd).transpose();
        sp.att.block(0, h * hd, L, hd).noalias() = sp.scores * sp.qkv.block(0, 2 * d + h * hd, L, hd);
      }
      sp.x.noalias() += sp.att * sp.w_proj.transpose();
      sp.hidden.noalias() = sp.x * sp.w_fc.transpose();
      sp.x.noalias() += sp.hidden * sp.w_fc_proj.transpose();
    }
    sp.qkv.rightCols(2 * d).noalias() = sp.x * sp.w_qkv.bottomRows(2 * d).transpose();
    sp.q_out.noalias() = sp.x_out * sp.w_qkv.topRows(d).transpose();
    for (int h = 0; h < hb; ++h) {
      sp.scores.topRows(1).noalias() = sp.q_out.row(0).segment(h * hd, hd) * sp.qkv.block(0, d + h * hd, L, hd).transpose();
      sp.x_out.row(0).segment(h * hd, hd).noalias() = sp.scores.topRows(1) * sp.qkv.block(0, 2 * d + h * hd, L, hd);
    }
    sp.x_out.noalias() += sp.q_out * sp.w_proj.transpose();
    sp.hidden_out.noalias() = sp.x_out * sp.w_fc.transpose();
    sp.x_out.noalias() += sp.hidden_out * sp.w_fc_proj.transpose();
    RowMat logits = sp.x_out * sp.head.transpose();
    benchmark::DoNotOptimize(logits.data());
  };
  // The observations dealt out round-robin over the threads: as many each as
  // the engine's pool hands out when observations cost the same.
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    std::vector<std::thread> pool;
    for (int t = 0; t < s.threads; ++t)
      pool.emplace_back([&, t] {
        for (int i = t; i < s.batch; i += s.threads) run_one(spaces[t]);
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
  std::printf("\nconfig %s, batch %d, %d threads\n", s.config.describe().c_str(), s.batch, s.threads);
  const double fast = r.counter("BM_EngineFast/0", "decisions/s"), slow = r.counter("BM_EngineSlow2Cycle/0", "decisions/s");
  const double fast_gf = r.counter("BM_EngineFast/0", "GFLOP/s"), gemm_gf = r.counter("BM_PlainGemmFastShapes", "GFLOP/s");
  std::printf("engine fast path:  %8.1f decisions/s  %7.1f GFLOP/s\n", fast, fast_gf);
  if (s.config.world) {
    std::printf("engine Slow(2):    %8.1f decisions/s\n", slow);
    std::printf("policy Slow(2) on 8 episodes (encoder + simulator included): %.1f decisions/s\n",
                r.counter("BM_PolicySlow2Steps", "decisions/s"));
  }
  std::printf("plain Eigen GEMM, same shapes: %7.1f GFLOP/s -> engine reaches %.0f %% of it\n", gemm_gf,
              100.0 * ratio(fast_gf, gemm_gf));
  // The same per CPU second of the process (robust to other load on the machine).
  const double cfast = r.counter("BM_EngineFast/0", "decisions/cpu-s"),
               cslow = r.counter("BM_EngineSlow2Cycle/0", "decisions/cpu-s");
  const double cfast_gf = r.counter("BM_EngineFast/0", "GFLOP/cpu-s"),
               cgemm_gf = r.counter("BM_PlainGemmFastShapes", "GFLOP/cpu-s");
  std::printf("per CPU second: fast %.1f decisions, Slow(2) %.1f decisions; engine %.1f GFLOP vs plain GEMM %.1f GFLOP"
              " -> %.0f %%\n",
              cfast, cslow, cfast_gf, cgemm_gf, 100.0 * ratio(cfast_gf, cgemm_gf));
  // Precision: decisions per CPU second against fp32 of this run.
  for (int p = 1; p <= 2; ++p) {
    const std::string arg = "/" + std::to_string(p);
    const char* name = precision_name(s.by_precision[p]->precision());
    std::printf("%s per CPU second: fast %.1f decisions = %.2fx fp32", name, r.counter("BM_EngineFast" + arg, "decisions/cpu-s"),
                ratio(r.counter("BM_EngineFast" + arg, "decisions/cpu-s"), cfast));
    if (s.config.world)
      std::printf(", Slow(2) cycle %.1f decisions = %.2fx fp32", r.counter("BM_EngineSlow2Cycle" + arg, "decisions/cpu-s"),
                  ratio(r.counter("BM_EngineSlow2Cycle" + arg, "decisions/cpu-s"), cslow));
    std::printf("\n");
  }
}

}  // namespace

BENCHMARK(BM_EngineFast)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_EngineSlow2Cycle)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_PolicySlow2Steps)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_PlainGemmFastShapes)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

int main(int argc, char** argv) { return mapfw::bench::run_benchmarks(argc, argv, print_summary); }
