// The engine against the libtorch forward of the same weights (the trainer's
// network, train/net.hpp), same observations, same thread count, same run:
// agent decisions per second of the fast path, and that both give the same
// logits. Built only where the trainer (libtorch) is part of the build.
//   build/bench/model/model_torch_bench     # small, batch 256, both cores (MAPFW_BENCH_* as model_bench)
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>

#include "mapfw/model/engine.hpp"
#include "mapfw/train/net.hpp"
#include "mapfw/train/weight_transfer.hpp"

using namespace mapfw;

namespace {

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

struct Setup {
  model::ModelConfig config =
      model::ModelConfig::preset(std::getenv("MAPFW_BENCH_CONFIG") ? std::getenv("MAPFW_BENCH_CONFIG") : "small");
  int batch = env_int("MAPFW_BENCH_BATCH", 256);
  int threads = env_int("MAPFW_BENCH_THREADS", std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  std::shared_ptr<const model::Weights> weights;
  std::shared_ptr<model::Engine> engine;
  train::MapfWorldNet net{nullptr};
  std::vector<uint8_t> tokens;
  torch::Tensor tokens_tensor;
  std::vector<float> actions;
  Setup() {
    weights = std::make_shared<const model::Weights>(model::random_weights(config, 1));
    engine = std::make_shared<model::Engine>(weights, model::EngineOptions{.threads = threads});
    net = train::MapfWorldNet(config);
    train::load_weights(net, *weights, "random weights");
    net->eval();
    torch::set_num_threads(threads);
    tokens.resize(static_cast<size_t>(batch) * 256);
    for (size_t i = 0; i < tokens.size(); ++i) tokens[i] = static_cast<uint8_t>((i * 7919 + i / 256) % 67);
    tokens_tensor = torch::from_blob(tokens.data(), {batch, 256}, torch::kUInt8).to(torch::kLong);
    actions.resize(static_cast<size_t>(batch) * 5);
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

double engine_rate = 0, torch_rate = 0, max_diff = -1;

void BM_EngineFast(benchmark::State& state) {
  Setup& s = setup();
  s.engine->fast(s.tokens, s.actions);
  for (auto _ : state) s.engine->fast(s.tokens, s.actions);
  state.counters["decisions/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * s.batch, benchmark::Counter::kIsRate);
}

void BM_TorchFast(benchmark::State& state) {
  Setup& s = setup();
  torch::NoGradGuard no_grad;
  torch::Tensor logits = s.net->forward_fast(s.tokens_tensor);
  // Same weights, same observations: the two implementations must agree.
  s.engine->fast(s.tokens, s.actions);
  const auto ours = torch::from_blob(s.actions.data(), {s.batch, 5}, torch::kFloat32);
  max_diff = (logits - ours).abs().max().item<double>();
  for (auto _ : state) benchmark::DoNotOptimize(s.net->forward_fast(s.tokens_tensor).data_ptr());
  state.counters["decisions/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * s.batch, benchmark::Counter::kIsRate);
}

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const double rate = r.counters.at("decisions/s");
      if (r.benchmark_name().rfind("BM_EngineFast", 0) == 0) engine_rate = rate;
      if (r.benchmark_name().rfind("BM_TorchFast", 0) == 0) torch_rate = rate;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const Setup& s = setup();
    std::printf("\nconfig %s, batch %d, %d threads\n", s.config.describe().c_str(), s.batch, s.threads);
    std::printf("engine fast path %.1f decisions/s, libtorch %.1f decisions/s -> %.2fx; max |logit difference| %.2e\n",
                engine_rate, torch_rate, torch_rate > 0 ? engine_rate / torch_rate : 0.0, max_diff);
  }
};

}  // namespace

BENCHMARK(BM_EngineFast)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_TorchFast)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
}
