// The C++ side of bench/python/bench_python.py: the very work each timed Python call does,
// called directly, so that the script can print the binding's overhead per call as the
// difference and the ratio. Prints one JSON object: microseconds per call of each case.
//   mapfw-bench-python-baseline MAPS_YAML MAP_NAME MODEL AGENTS TOKEN_AGENTS TOKEN_MAP
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/solvers/solvers.hpp"
#include "mapfw/tokens/encoder.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kObservationCalls = 3;

// Microseconds per call: the fastest of 5 rounds of `calls` calls (the least disturbed by the
// machine's other load), after one warm-up round. The Python side measures the same way.
double us_per_call(int calls, const std::function<void()>& call) {
  for (int i = 0; i < calls; ++i) call();
  double best = 1e300;
  for (int round = 0; round < 5; ++round) {
    const auto t0 = Clock::now();
    for (int i = 0; i < calls; ++i) call();
    best = std::min(best, std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / calls);
  }
  return best;
}

mapfw::MapSpec pick(const std::string& path, const std::string& name) {
  for (auto& m : mapfw::load_maps(path))
    if (m.name == name || name.empty()) return m;
  throw std::runtime_error("no map " + name + " in " + path);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s MAPS_YAML MAP_NAME MODEL AGENTS TOKEN_AGENTS TOKEN_MAP\n", argv[0]);
    return 2;
  }
  using namespace mapfw;
  const MapSpec map = pick(argv[1], argv[2]);
  const int agents = std::stoi(argv[4]), token_agents = std::stoi(argv[5]);
  const MapSpec token_map = pick(argv[6], "");
  auto cache = std::make_shared<DistanceCache>(map.grid);
  const Instance inst = make_instance(map, agents, 0);

  std::printf("{");
  std::printf("\"instance\": %.3f", us_per_call(200, [&] { (void)make_instance(map, agents, 0); }));

  {  // Env.step: the simulator's step and the tokenizer's (the env keeps both at the same step), and
     // what Env.step returns: positions, who is on its goal, done, the metrics
    Simulator sim(map.grid, inst, {OnTarget::Nothing, 1 << 30}, cache);
    tokens::ObservationEncoder enc(cache);
    enc.reset(sim);
    std::vector<Action> waits(agents, kWait);
    std::vector<CellId> positions;
    std::vector<uint8_t> on_goal(agents);
    long sink = 0;
    std::printf(", \"env_step\": %.3f", us_per_call(2000, [&] {
      sim.step(waits);
      enc.step(sim);
      positions = sim.positions();
      for (int i = 0; i < agents; ++i) on_goal[i] = sim.on_goal(i);
      sink += sim.metrics().soc + sim.done();
    }));
    if (sink == -1) std::printf(" ");  // keeps the results used
    std::vector<uint8_t> tokens(static_cast<size_t>(agents) * tokens::kSeqLen);
    std::printf(", \"env_observations\": %.3f", us_per_call(200, [&] { enc.encode_all(tokens); }));
  }

  {  // observations(map, positions, goals) for many agents, cold: a map no call used before, so every
     // table is built (the maps are made beforehand, as the Python side makes its Map objects)
    const Instance many = make_instance(token_map, token_agents, 0);
    std::vector<uint8_t> tokens(static_cast<size_t>(token_agents) * tokens::kSeqLen);
    std::vector<std::shared_ptr<DistanceCache>> fresh;
    for (int i = 0; i < kObservationCalls * 6; ++i) fresh.push_back(std::make_shared<DistanceCache>(token_map.grid));
    size_t next = 0;
    std::printf(", \"observations_cold\": %.3f", us_per_call(kObservationCalls, [&] {
      tokens::ObservationEncoder enc(fresh[next++]);
      enc.reset(many.starts, many.goals);
      enc.encode_all(tokens);
    }));
  }

  {  // solve: LaCAM*'s first solution
    solvers::SolveOptions o;
    o.time_limit_ms = 60000;
    o.anytime = false;
    std::printf(", \"solve_first\": %.3f", us_per_call(20, [&] {
      (void)solvers::solve_lacam(map.grid, inst, o, cache);  // the map's tables, as mapfw.solve uses its Map's
    }));
  }

  {  // Model.fast on the agents' observations
    model::EngineOptions eo;
    eo.threads = 1;
    auto engine = model::load_engine(argv[3], eo);
    Simulator sim(map.grid, inst, {OnTarget::Nothing, 128}, cache);
    tokens::ObservationEncoder enc(cache);
    enc.reset(sim);
    std::vector<uint8_t> tokens(static_cast<size_t>(agents) * tokens::kSeqLen);
    enc.encode_all(tokens);
    std::vector<float> logits(static_cast<size_t>(agents) * 5);
    std::printf(", \"model_fast\": %.3f", us_per_call(20, [&] { engine->fast(tokens, logits); }));
  }
  std::printf("}\n");
  return 0;
}
