#pragma once
// One episode recorded step by step for rendering: every agent's position at
// every step, plus optional overlay layers from probes. The overlays are the
// extension point for policies that predict (MAPF-World Slow/Thinking put the
// world model's predicted next positions there); nothing fills them unless a
// probe is given.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mapfw/core/instance.hpp"
#include "mapfw/core/policy.hpp"
#include "mapfw/core/simulator.hpp"

namespace mapfw::report {

struct TraceOverlay {
  std::string label;                        // e.g. "predicted next position"
  std::vector<std::vector<CellId>> cells;   // cells[t][agent] shown during step t; kNoCell = nothing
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
// the simulator applies them; returns one cell per agent (kNoCell for none).
class StepProbe {
 public:
  virtual ~StepProbe() = default;
  virtual std::string label() const = 0;
  virtual std::vector<CellId> observe(const Simulator& sim, const BatchPolicy& policy,
                                      const std::vector<Action>& chosen) = 0;
};

// Runs one episode of `policy` on `grid` and records it.
EpisodeTrace record_episode(const Grid& grid, const Instance& instance, const SimConfig& config, BatchPolicy& policy,
                            uint64_t seed, const std::vector<StepProbe*>& probes = {});

}  // namespace mapfw::report
