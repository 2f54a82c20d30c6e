#include "mapfw/eval/greedy_policy.hpp"

namespace mapfw::eval {

void GreedyPolicy::reset(const Simulator& sim, uint64_t) {
  cache_ = sim.distances_or_new();
  tables_.clear();
  for (CellId g : sim.goals()) tables_.push_back(&cache_->table(g));
}

void GreedyPolicy::act(const Simulator& sim, std::vector<Action>& actions) {
  const Grid& grid = sim.grid();
  for (int i = 0; i < sim.num_agents(); ++i) {
    const CellId v = sim.positions()[i];
    int best = tables_[i]->get(v);
    Action choice = kWait;
    for (Action a = 1; a < kNumActions; ++a) {
      const CellId u = grid.move(v, a);
      if (u == kNoCell) continue;
      const int d = tables_[i]->get(u);
      if (d < best) {
        best = d;
        choice = a;
      }
    }
    actions[i] = choice;
  }
}

}  // namespace mapfw::eval
