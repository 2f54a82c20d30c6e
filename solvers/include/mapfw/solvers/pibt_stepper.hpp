#pragma once
// The PIBT state of one simulated episode (distances, adjacency, the step,
// priorities carried between steps), driven one simulator step at a time. The
// PIBT and LaCAM* policies act through it, and so does the collision shield of
// the learned policies, which hands in each agent's action preferences.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "mapfw/core/simulator.hpp"
#include "mapfw/solvers/agent_distances.hpp"
#include "mapfw/solvers/pibt.hpp"
#include "mapfw/solvers/priorities.hpp"

namespace mapfw::solvers {

class PibtStepper {
 public:
  // Distances from `distances` (a cache of the simulator's map), by default the simulator's own.
  PibtStepper(const Simulator& sim, uint64_t seed, bool swap, std::shared_ptr<DistanceCache> distances = nullptr);

  // One PIBT step for every active agent of `sim` (absent agents wait); the
  // joint move has no vertex and no swap conflict. With `action_scores` (5 per
  // agent in Action order, higher preferred; PibtStep::set_action_scores) the
  // agents try their moves in the order of their scores instead of by distance.
  void act(const Simulator& sim, std::vector<Action>& actions, std::span<const float> action_scores = {});

 private:
  std::vector<CellId> goals_;  // a copy: the simulator may move during an episode
  AgentDistances dist_;
  Adjacency adjacency_;
  PibtStep step_;
  Priorities priorities_;
  Config from_, to_;
  std::vector<int> order_;
};

}  // namespace mapfw::solvers
