// A neighbourhood for maps where agents wait for their goals: with sum-of-costs
// an agent can only come to rest on its goal after everybody else has passed
// that cell, so an agent whose goal lies on a busy corridor arrives when the
// traffic through it ends, however short its own way. On lak303d with 1000
// agents, a fifth of the agents arrive exactly at that release time in a 10 s
// plan, with 43 % of the total delay. This neighbourhood takes such an agent
// and the agents passing its goal after it could have arrived, the latest
// first (they fix the release time): replanned together, they can pass
// earlier, take another way, or let it park earlier.
#include <algorithm>

#include "lns_refiner.hpp"

namespace mapfw::solvers::lns {

namespace {
// The most goal-delayed of this many random agents (64 was worse: the same few
// hopeless agents every time).
constexpr int kBlockedSamples = 16;
}  // namespace

void Refiner::pick_goal_blockers(int k, std::vector<int>& out) {
  // Delay owed to the goal's release: arrival - lower bound, counted only up to
  // the last time somebody else is on the goal.
  int chosen = -1;
  long chosen_delay = 0;
  for (int s = 0; s < kBlockedSamples; ++s) {
    const int a = static_cast<int>(rng_.below(n_));
    if (in_set_[a]) continue;
    const int lb = lower_bounds_[a];
    const int arrival = static_cast<int>(paths_[a].size()) - 1;
    if (arrival <= lb) continue;
    int release = 0;
    res_.for_each_visit(inst_.goals[a], [&](int t, int who) {
      if (who != a && t < arrival) release = t + 1;
    });
    const long delay = std::min(arrival, release) - lb;
    if (delay > chosen_delay) {
      chosen = a;
      chosen_delay = delay;
    }
  }
  if (chosen < 0) return;  // none waits for its goal: random agents instead
  take(chosen, out);
  visits_scratch_.clear();
  const int lb = lower_bounds_[chosen];
  res_.for_each_visit(inst_.goals[chosen], [&](int t, int who) {
    if (who != chosen && t >= lb) visits_scratch_.emplace_back(t, who);
  });
  for (auto it = visits_scratch_.rbegin(); it != visits_scratch_.rend() && static_cast<int>(out.size()) < k; ++it) {
    take(it->second, out);
  }
}

}  // namespace mapfw::solvers::lns
