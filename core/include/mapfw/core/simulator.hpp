#pragma once
// The step simulator with POGEMA's `soft` collision system (reference/pogema.md
// §1.5, SPEC §3). Positions are the only state; occupancy is derived from them
// at every step.
#include <cstdint>
#include <memory>
#include <vector>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/grid.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/metrics.hpp"

namespace mapfw {

enum class OnTarget { Nothing, Finish };

struct SimConfig {
  OnTarget on_target = OnTarget::Nothing;
  int max_steps = 128;
};

class Simulator {
 public:
  // `distances`: the cache of `grid` that what acts in this episode (solvers, the tokenizer, a
  // shield) reads its tables from; none: each of them makes its own (see distances_or_new).
  Simulator(const Grid& grid, Instance instance, SimConfig config = {}, std::shared_ptr<DistanceCache> distances = nullptr);

  // Resolves one joint action (one entry per agent, values 0..4) and applies it.
  // Returns the actions actually executed: wait where a move was reverted.
  const std::vector<Action>& step(const std::vector<Action>& actions);

  const Grid& grid() const { return *grid_; }
  const Instance& instance() const { return instance_; }
  const SimConfig& config() const { return config_; }
  // The episode's distance cache, or a new one of the grid where it was given none. A caller
  // whose parts must share tables calls this once and hands the result to each.
  std::shared_ptr<DistanceCache> distances_or_new() const;
  int num_agents() const { return instance_.size(); }
  const std::vector<CellId>& positions() const { return positions_; }
  const std::vector<CellId>& goals() const { return instance_.goals; }
  // Actions executed in the last step (all wait before the first).
  const std::vector<Action>& executed() const { return executed_; }
  // False once an agent has left the map ("finish" mode).
  bool active(int agent) const { return active_[agent] != 0; }
  bool on_goal(int agent) const { return positions_[agent] == instance_.goals[agent]; }
  int t() const { return t_; }
  bool all_on_goal() const { return on_goal_count_ == num_agents(); }
  // True when every agent is on its goal ("nothing"), has arrived ("finish"), or the horizon is reached.
  bool done() const;
  // Metrics of the episode so far (final once done()); wall_ms is left 0.
  EpisodeMetrics metrics() const;

 private:
  void resolve(const std::vector<Action>& actions);

  const Grid* grid_;
  std::shared_ptr<DistanceCache> distances_;
  Instance instance_;
  SimConfig config_;
  std::vector<CellId> positions_;
  std::vector<Action> executed_;
  std::vector<uint8_t> active_;
  std::vector<int> solved_since_;  // step index since which the agent stays on its goal, -1 if not
  int on_goal_count_ = 0;
  int arrived_count_ = 0;
  int t_ = 0;
  // Scratch arrays over cells, reset after every step (only touched entries).
  std::vector<int32_t> occupant_, winner_;
  std::vector<CellId> target_;
  std::vector<int32_t> stack_;
};

}  // namespace mapfw
