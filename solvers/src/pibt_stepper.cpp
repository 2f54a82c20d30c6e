#include "mapfw/solvers/pibt_stepper.hpp"

#include <stdexcept>
#include <string>

namespace mapfw::solvers {

PibtStepper::PibtStepper(const Simulator& sim, uint64_t seed, bool swap, std::shared_ptr<DistanceCache> distances)
    : goals_(sim.goals()),
      dist_(distances ? std::move(distances) : sim.distances_or_new(), sim.instance()),
      adjacency_(sim.grid()),
      step_(sim.grid(), adjacency_, goals_, dist_, seed, swap),
      priorities_(sim.grid(), sim.instance(), dist_) {}

void PibtStepper::act(const Simulator& sim, std::vector<Action>& actions, std::span<const float> action_scores) {
  const int n = sim.num_agents();
  if (!action_scores.empty() && action_scores.size() != static_cast<size_t>(n) * 5)
    throw std::invalid_argument("PIBT step: " + std::to_string(action_scores.size()) + " action scores for " +
                                std::to_string(n) + " agents (5 per agent expected)");
  from_.assign(sim.positions().begin(), sim.positions().end());
  for (int i = 0; i < n; ++i) {
    if (!sim.active(i)) from_[i] = kNoCell;
  }
  priorities_.sorted_order(order_);
  to_.assign(n, kNoCell);
  actions.assign(n, kWait);
  step_.set_action_scores(action_scores.empty() ? nullptr : action_scores.data());
  const bool ok = step_.generate(from_, to_, order_);
  step_.set_action_scores(nullptr);
  if (!ok) return;  // all wait (cannot happen unconstrained)
  for (int i = 0; i < n; ++i) {
    if (from_[i] != kNoCell) actions[i] = static_cast<Action>(sim.grid().action_between(from_[i], to_[i]));
  }
  priorities_.advance(to_, goals_);
}

}  // namespace mapfw::solvers
