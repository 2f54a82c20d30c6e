#pragma once
// One episode recorded step by step for rendering: every agent's position at
// every step, plus optional overlay layers from probes: predicted next
// positions (MAPF-World Slow/Thinking put the world model's there, see
// world_prediction.hpp); nothing fills them unless a probe is given.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mapfw/core/instance.hpp"
#include "mapfw/core/policy.hpp"
#include "mapfw/core/simulator.hpp"

namespace mapfw::report {

// What a probe saw at one step: a cell per agent to draw (kNoCell: nothing) and
// how many agents it made a prediction for. A prediction that names no cell
// (counted in `predictions`, kNoCell in `cells`) is a wrong one.
struct ProbeFrame {
  std::vector<CellId> cells;
  int predictions = 0;
};

// An overlay is a prediction of every agent's next position: frame t is shown
// during step t and is about the positions at step t+1.
struct TraceOverlay {
  std::string label;                // e.g. "predicted next position (world model)"
  std::vector<ProbeFrame> frames;   // one per step
};

struct EpisodeTrace {
  Grid grid;
  std::string map_name, solver;
  std::vector<CellId> goals;
  std::vector<std::vector<CellId>> positions;  // positions[t][agent], t = 0..steps
  std::vector<TraceOverlay> overlays;
  EpisodeMetrics metrics;
  int steps() const { return static_cast<int>(positions.size()) - 1; }
};

// Looks at the episode after the policy chose its actions for a step and before
// the simulator applies them.
class StepProbe {
 public:
  virtual ~StepProbe() = default;
  virtual std::string label() const = 0;
  virtual ProbeFrame observe(const Simulator& sim, const BatchPolicy& policy, const std::vector<Action>& chosen) = 0;
};

// How many predictions came true: the predicted cell equals the agent's real
// position one step later.
struct PredictionScore {
  int correct = 0, predictions = 0;
  double fraction() const { return predictions ? static_cast<double>(correct) / predictions : 0.0; }
};
PredictionScore score_frame(const EpisodeTrace& trace, const TraceOverlay& overlay, int t);
PredictionScore score_overlay(const EpisodeTrace& trace, const TraceOverlay& overlay);  // all steps together

// Runs one episode of `policy` on `grid` and records it; `on_step(t)` (if
// given) after every step t = 1.. for progress output.
EpisodeTrace record_episode(const Grid& grid, const Instance& instance, const SimConfig& config, BatchPolicy& policy,
                            uint64_t seed, const std::vector<StepProbe*>& probes = {},
                            const std::function<void(int)>& on_step = {});

}  // namespace mapfw::report
