#include "mapfw/report/episode_trace.hpp"

#include <chrono>

namespace mapfw::report {

EpisodeTrace record_episode(const Grid& grid, const Instance& instance, const SimConfig& config, BatchPolicy& policy,
                            uint64_t seed, const std::vector<StepProbe*>& probes,
                            const std::function<void(int)>& on_step) {
  EpisodeTrace trace;
  trace.grid = grid;
  trace.goals = instance.goals;
  for (auto* p : probes) trace.overlays.push_back({p->label(), {}});
  // The batch interface with a batch of one, as run_episodes drives it, but
  // stopping after every step to record the positions.
  const auto t0 = std::chrono::steady_clock::now();
  Simulator sim(trace.grid, instance, config);
  const Simulator* sims[] = {&sim};
  const uint64_t seeds[] = {seed};
  const int slots[] = {0};
  std::vector<Action> actions(static_cast<size_t>(sim.num_agents()), kWait);
  policy.reset(sims, seeds);
  trace.positions.push_back(sim.positions());
  while (!sim.done()) {
    policy.act(sims, slots, std::span<std::vector<Action>>(&actions, 1));
    for (size_t k = 0; k < probes.size(); ++k) trace.overlays[k].frames.push_back(probes[k]->observe(sim, policy, actions));
    sim.step(actions);
    trace.positions.push_back(sim.positions());
    if (on_step) on_step(sim.t());
  }
  trace.metrics = sim.metrics();
  trace.metrics.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return trace;
}

PredictionScore score_frame(const EpisodeTrace& trace, const TraceOverlay& overlay, int t) {
  const ProbeFrame& frame = overlay.frames.at(static_cast<size_t>(t));
  const std::vector<CellId>& next = trace.positions.at(static_cast<size_t>(t) + 1);
  PredictionScore s;
  s.predictions = frame.predictions;
  for (size_t a = 0; a < frame.cells.size() && a < next.size(); ++a) s.correct += frame.cells[a] != kNoCell && frame.cells[a] == next[a];
  return s;
}

PredictionScore score_overlay(const EpisodeTrace& trace, const TraceOverlay& overlay) {
  PredictionScore total;
  for (int t = 0; t < static_cast<int>(overlay.frames.size()); ++t) {
    const PredictionScore s = score_frame(trace, overlay, t);
    total.correct += s.correct;
    total.predictions += s.predictions;
  }
  return total;
}

}  // namespace mapfw::report
