#include "mapfw/core/simulator.hpp"

#include <stdexcept>

namespace mapfw {

Simulator::Simulator(const Grid& grid, Instance instance, SimConfig config, std::shared_ptr<DistanceCache> distances)
    : grid_(&grid), distances_(std::move(distances)), instance_(std::move(instance)), config_(config) {
  if (distances_ && (distances_->grid().rows() != grid.rows() || distances_->grid().cols() != grid.cols()))
    throw std::invalid_argument("Simulator: the distance cache is of another map");
  const int n = instance_.size();
  if (static_cast<int>(instance_.goals.size()) != n) throw std::invalid_argument("Simulator: starts and goals differ in number");
  positions_ = instance_.starts;
  executed_.assign(n, kWait);
  active_.assign(n, 1);
  solved_since_.assign(n, -1);
  target_.assign(n, kNoCell);
  occupant_.assign(grid.size(), -1);
  winner_.assign(grid.size(), -1);
  for (int i = 0; i < n; ++i) {
    if (!grid.is_free(positions_[i])) throw std::invalid_argument("Simulator: agent " + std::to_string(i) + " starts on an obstacle");
    if (positions_[i] == instance_.goals[i]) {
      solved_since_[i] = 0;
      ++on_goal_count_;
    }
  }
}

std::shared_ptr<DistanceCache> Simulator::distances_or_new() const {
  return distances_ ? distances_ : std::make_shared<DistanceCache>(*grid_);
}

bool Simulator::done() const {
  if (t_ >= config_.max_steps) return true;
  if (config_.on_target == OnTarget::Finish) return arrived_count_ == num_agents();
  return all_on_goal();
}

void Simulator::resolve(const std::vector<Action>& actions) {
  // POGEMA `soft` (reference/pogema.md §1.5), in four passes over the agents:
  //  1. each active agent claims the cell its action leads to; a move into an
  //     obstacle or off the map becomes a wait;
  //  2. two agents that would traverse one edge in opposite directions both wait;
  //  3. among the movers into one cell the lowest index is the only candidate;
  //  4. a mover into the cell of an agent that stays waits too, cascading back
  //     along following chains. Rotations and following are left alone.
  const int n = num_agents();
  const Grid& g = *grid_;
  for (int i = 0; i < n; ++i) {
    if (!active_[i]) continue;
    occupant_[positions_[i]] = i;
    const Action a = actions[i] < kNumActions ? actions[i] : kWait;
    const CellId to = g.move(positions_[i], a);
    target_[i] = to == kNoCell ? positions_[i] : to;
  }
  for (int i = 0; i < n; ++i) {  // 2. swaps
    if (!active_[i] || target_[i] == positions_[i]) continue;
    const int j = occupant_[target_[i]];
    if (j > i && target_[j] == positions_[i]) {
      target_[i] = positions_[i];
      target_[j] = positions_[j];
    }
  }
  stack_.clear();
  for (int i = 0; i < n; ++i) {  // 3. lowest index wins a contested cell
    if (!active_[i]) continue;
    if (target_[i] == positions_[i]) {
      stack_.push_back(i);
      continue;
    }
    int32_t& w = winner_[target_[i]];
    if (w < 0) {
      w = i;
    } else {
      target_[i] = positions_[i];  // a higher index than the winner
      stack_.push_back(i);
    }
  }
  while (!stack_.empty()) {  // 4. stayers block whoever moves into their cell
    const int s = stack_.back();
    stack_.pop_back();
    int32_t& w = winner_[positions_[s]];
    if (w >= 0 && w != s && target_[w] == positions_[s]) {
      target_[w] = positions_[w];
      stack_.push_back(w);
    }
    w = -1;
  }
  for (int i = 0; i < n; ++i) {
    if (!active_[i]) {
      executed_[i] = kWait;
      continue;
    }
    occupant_[positions_[i]] = -1;
    winner_[target_[i]] = -1;
    executed_[i] = target_[i] == positions_[i] ? kWait : static_cast<Action>(g.action_between(positions_[i], target_[i]));
  }
  for (int i = 0; i < n; ++i)
    if (active_[i]) positions_[i] = target_[i];
}

const std::vector<Action>& Simulator::step(const std::vector<Action>& actions) {
  if (static_cast<int>(actions.size()) != num_agents())
    throw std::invalid_argument("Simulator::step: " + std::to_string(actions.size()) + " actions for " +
                                std::to_string(num_agents()) + " agents");
  if (done()) throw std::logic_error("Simulator::step: the episode is over");
  resolve(actions);
  const int step_index = t_;
  ++t_;
  for (int i = 0; i < num_agents(); ++i) {
    if (!active_[i]) continue;
    const bool here = positions_[i] == instance_.goals[i];
    const bool was = solved_since_[i] >= 0;
    if (here && !was) {
      solved_since_[i] = step_index;
      ++on_goal_count_;
    } else if (!here && was) {
      solved_since_[i] = -1;
      --on_goal_count_;
    }
    if (here && config_.on_target == OnTarget::Finish) {
      active_[i] = 0;  // the agent leaves the map and stops blocking
      ++arrived_count_;
    }
  }
  return executed_;
}

EpisodeMetrics Simulator::metrics() const {
  // POGEMA: an agent's solve time is the step index since which it stays on its
  // goal; it costs solve time + 1; an agent not on its goal costs the steps taken.
  EpisodeMetrics m;
  m.steps = t_;
  const int n = num_agents();
  int success = 0;
  for (int i = 0; i < n; ++i) {
    const bool ok = solved_since_[i] >= 0;
    const long cost = ok ? (t_ == 0 ? 0 : solved_since_[i] + 1) : t_;
    success += ok;
    m.soc += cost;
    m.makespan = std::max<int>(m.makespan, static_cast<int>(cost));
  }
  m.isr = n ? static_cast<double>(success) / n : 1.0;
  m.csr = success == n ? 1.0 : 0.0;
  return m;
}

}  // namespace mapfw
