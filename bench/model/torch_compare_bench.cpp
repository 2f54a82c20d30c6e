// The engine against the libtorch forward of the same weights (the trainer's
// network, train/net.hpp), same observations, same thread count, same run:
// agent decisions per second of the fast path and of the Slow(2) cycle (two
// joint fast+world passes and one fast pass per three decisions), and that both
// implementations give the same logits. Built only where the trainer (libtorch)
// is part of the build (docs/model.md, "Performance").
//   build/bench/model/model_torch_bench     # small, batch 256, both cores (MAPFW_BENCH_* as model_bench)
//   MAPFW_BENCH_CONFIG=gpt-6m build/bench/model/model_torch_bench   # MAPF-GPT's shapes: the fast path only
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "bench_config.hpp"
#include "bench_summary.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/train/net.hpp"
#include "mapfw/train/weight_transfer.hpp"

using namespace mapfw;

namespace {

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Setup {
  model::ModelConfig config = bench::bench_config();
  int batch = env_int("MAPFW_BENCH_BATCH", 256);
  int threads = env_int("MAPFW_BENCH_THREADS", std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  std::shared_ptr<const model::Weights> weights;
  std::shared_ptr<model::Engine> engine;
  train::MapfWorldNet net{nullptr};
  std::vector<uint8_t> tokens;
  std::vector<float> sre, actions, world;
  torch::Tensor tokens_tensor, sre_tensor;
  double fast_diff = -1, world_diff = -1;  // largest |engine - libtorch| over the batch

  Setup() {
    // The trainer's network always has a world branch: a fast-only model is compared
    // through a network with no world blocks whose fast path holds the same tensors.
    model::ModelConfig torch_config = config;
    if (!config.world) {
      torch_config.world = true;
      torch_config.world_layers = 0;
      torch_config.world_heads = config.backbone_heads;
    }
    const model::Weights full = model::random_weights(torch_config, 1);
    model::Weights ours(config);
    for (const auto& spec : ours.specs()) {
      const auto from = full.tensor(spec.name);
      std::copy(from.begin(), from.end(), ours.tensor(spec.name).begin());
    }
    weights = std::make_shared<const model::Weights>(std::move(ours));
    engine = std::make_shared<model::Engine>(weights, model::EngineOptions{.threads = threads});
    net = train::MapfWorldNet(torch_config);
    train::load_weights(net, full, "random weights");
    net->eval();
    torch::set_num_threads(threads);
    tokens.resize(static_cast<size_t>(batch) * 256);
    for (size_t i = 0; i < tokens.size(); ++i) tokens[i] = static_cast<uint8_t>((i * 7919 + i / 256) % 67);
    sre.resize(tokens.size() * 3);
    for (size_t i = 0; i < sre.size(); ++i) sre[i] = static_cast<float>((i * 37) % 11) / 5.0f - 1.0f;
    actions.resize(static_cast<size_t>(batch) * 5);
    world.resize(tokens.size() * config.vocab);
    tokens_tensor = torch::from_blob(tokens.data(), {batch, 256}, torch::kUInt8).to(torch::kLong);
    sre_tensor = torch::from_blob(sre.data(), {batch, 256, 3}, torch::kFloat32).clone();
    check_agreement();
  }

  // Same weights, same observations: both implementations must give the same logits.
  void check_agreement() {
    torch::InferenceMode guard;
    if (!config.world) {
      engine->fast(tokens, actions);
      const auto ours_fast = torch::from_blob(actions.data(), {batch, 5}, torch::kFloat32);
      fast_diff = (net->forward_fast(tokens_tensor) - ours_fast).abs().max().item<double>();
      return;
    }
    engine->hybrid(tokens, sre, actions, world);
    const train::NetOutput out = net->forward_joint(tokens_tensor, sre_tensor);
    const auto ours_fast = torch::from_blob(actions.data(), {batch, 5}, torch::kFloat32);
    const auto ours_world = torch::from_blob(world.data(), {batch, 256, config.vocab}, torch::kFloat32);
    fast_diff = (out.fast_logits - ours_fast).abs().max().item<double>();
    world_diff = (out.world_logits - ours_world).abs().max().item<double>();
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

void report(benchmark::State& state, double decisions, double cpu_seconds) {
  state.counters["decisions/s"] = benchmark::Counter(decisions, benchmark::Counter::kIsRate);
  state.counters["decisions/cpu-s"] = decisions / cpu_seconds;
}

void BM_EngineFast(benchmark::State& state) {
  Setup& s = setup();
  s.engine->fast(s.tokens, s.actions);
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) s.engine->fast(s.tokens, s.actions);
  report(state, static_cast<double>(state.iterations()) * s.batch, process_cpu_seconds() - cpu0);
}

void BM_TorchFast(benchmark::State& state) {
  Setup& s = setup();
  torch::InferenceMode guard;
  benchmark::DoNotOptimize(s.net->forward_fast(s.tokens_tensor).data_ptr());
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) benchmark::DoNotOptimize(s.net->forward_fast(s.tokens_tensor).data_ptr());
  report(state, static_cast<double>(state.iterations()) * s.batch, process_cpu_seconds() - cpu0);
}

// Slow(2)'s cycle of three decisions: two joint fast+world passes, one fast pass.
void BM_EngineSlow2Cycle(benchmark::State& state) {
  Setup& s = setup();
  if (!s.config.world) return state.SkipWithError("a fast-only model has no world head");
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    s.engine->hybrid(s.tokens, s.sre, s.actions, s.world);
    s.engine->hybrid(s.tokens, s.sre, s.actions, s.world);
    s.engine->fast(s.tokens, s.actions);
  }
  report(state, 3.0 * static_cast<double>(state.iterations()) * s.batch, process_cpu_seconds() - cpu0);
}

void BM_TorchSlow2Cycle(benchmark::State& state) {
  Setup& s = setup();
  if (!s.config.world) return state.SkipWithError("a fast-only model has no world head");
  torch::InferenceMode guard;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    for (int k = 0; k < 2; ++k) {
      const train::NetOutput out = s.net->forward_joint(s.tokens_tensor, s.sre_tensor);
      benchmark::DoNotOptimize(out.world_logits.data_ptr());
    }
    benchmark::DoNotOptimize(s.net->forward_fast(s.tokens_tensor).data_ptr());
  }
  report(state, 3.0 * static_cast<double>(state.iterations()) * s.batch, process_cpu_seconds() - cpu0);
}

// One line per path: engine against libtorch, per wall and per CPU second.
void print_line(const mapfw::bench::BenchResults& r, const char* what, const std::string& engine,
                const std::string& torch_name) {
  using mapfw::bench::ratio;
  if (!r.has(engine) || !r.has(torch_name)) return;  // filtered out (--benchmark_filter)
  const double wall_e = r.counter(engine, "decisions/s"), wall_t = r.counter(torch_name, "decisions/s");
  const double cpu_e = r.counter(engine, "decisions/cpu-s"), cpu_t = r.counter(torch_name, "decisions/cpu-s");
  std::printf("%s: engine %8.1f decisions/s, libtorch %8.1f decisions/s -> %.2fx   (per CPU second: %.1f vs %.1f -> %.2fx)\n",
              what, wall_e, wall_t, ratio(wall_e, wall_t), cpu_e, cpu_t, ratio(cpu_e, cpu_t));
}

void print_summary(const mapfw::bench::BenchResults& r) {
  const Setup& s = setup();
  std::printf("\nconfig %s, batch %d, %d threads (libtorch %d intra-op threads)\n", s.config.describe().c_str(),
              s.batch, s.threads, torch::get_num_threads());
  if (s.config.world)
    std::printf("max |engine - libtorch| logits: fast %.2e, world %.2e\n", s.fast_diff, s.world_diff);
  else
    std::printf("max |engine - libtorch| logits: fast %.2e (a fast-only model: no world head)\n", s.fast_diff);
  print_line(r, "fast path", "BM_EngineFast", "BM_TorchFast");
  print_line(r, "Slow(2)  ", "BM_EngineSlow2Cycle", "BM_TorchSlow2Cycle");
}

}  // namespace

BENCHMARK(BM_EngineFast)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_TorchFast)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_EngineSlow2Cycle)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_TorchSlow2Cycle)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

int main(int argc, char** argv) { return mapfw::bench::run_benchmarks(argc, argv, print_summary); }
