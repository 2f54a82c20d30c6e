#include "mapfw/core/policy.hpp"

#include <chrono>

namespace mapfw {

void PerEpisodeBatch::reset(std::span<const Simulator* const> sims, std::span<const uint64_t> seeds) {
  policies_.clear();
  for (size_t i = 0; i < sims.size(); ++i) {
    policies_.push_back(factory_());
    policies_.back()->reset(*sims[i], seeds[i]);
  }
}

void PerEpisodeBatch::act(std::span<const Simulator* const> sims, std::span<const int> slots,
                          std::span<std::vector<Action>> actions) {
  for (size_t k = 0; k < slots.size(); ++k) policies_[slots[k]]->act(*sims[slots[k]], actions[k]);
}

EpisodeMetrics run_episode(Simulator& sim, Policy& policy, uint64_t seed) {
  const auto start = std::chrono::steady_clock::now();
  policy.reset(sim, seed);
  std::vector<Action> actions(sim.num_agents(), kWait);
  while (!sim.done()) {
    policy.act(sim, actions);
    sim.step(actions);
  }
  EpisodeMetrics m = sim.metrics();
  m.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return m;
}

std::vector<EpisodeMetrics> run_episodes(std::vector<Simulator>& sims, BatchPolicy& policy, std::span<const uint64_t> seeds) {
  // Wall time per episode is the batch's elapsed time until that episode ended:
  // the episodes share every forward pass, so no finer split is meaningful.
  const auto start = std::chrono::steady_clock::now();
  std::vector<const Simulator*> views;
  for (auto& s : sims) views.push_back(&s);
  policy.reset(views, seeds);
  std::vector<EpisodeMetrics> out(sims.size());
  std::vector<int> slots;
  std::vector<std::vector<Action>> actions;
  auto finish = [&](size_t i) {
    out[i] = sims[i].metrics();
    out[i].wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  };
  for (size_t i = 0; i < sims.size(); ++i)
    if (sims[i].done()) finish(i);
  while (true) {
    slots.clear();
    for (size_t i = 0; i < sims.size(); ++i)
      if (!sims[i].done()) slots.push_back(static_cast<int>(i));
    if (slots.empty()) break;
    actions.resize(slots.size());
    for (size_t k = 0; k < slots.size(); ++k) actions[k].assign(sims[slots[k]].num_agents(), kWait);
    policy.act(views, slots, actions);
    for (size_t k = 0; k < slots.size(); ++k) {
      sims[slots[k]].step(actions[k]);
      if (sims[slots[k]].done()) finish(slots[k]);
    }
  }
  return out;
}

}  // namespace mapfw
