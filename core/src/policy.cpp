#include "mapfw/core/policy.hpp"

#include <chrono>

namespace mapfw {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
}  // namespace

void PerEpisodeBatch::reset(std::span<const Simulator* const> sims, std::span<const uint64_t> seeds) {
  policies_.clear();
  policy_ms_.assign(sims.size(), 0.0);
  for (size_t i = 0; i < sims.size(); ++i) {
    const auto t0 = Clock::now();
    policies_.push_back(factory_());
    policies_.back()->reset(*sims[i], seeds[i]);
    policy_ms_[i] += ms_since(t0);
  }
}

void PerEpisodeBatch::act(std::span<const Simulator* const> sims, std::span<const int> slots,
                          std::span<std::vector<Action>> actions) {
  for (size_t k = 0; k < slots.size(); ++k) {
    const auto t0 = Clock::now();
    policies_[slots[k]]->act(*sims[slots[k]], actions[k]);
    policy_ms_[slots[k]] += ms_since(t0);
  }
}

EpisodeMetrics run_episode(Simulator& sim, Policy& policy, uint64_t seed) {
  const auto start = Clock::now();
  policy.reset(sim, seed);
  std::vector<Action> actions(sim.num_agents(), kWait);
  while (!sim.done()) {
    policy.act(sim, actions);
    sim.step(actions);
  }
  EpisodeMetrics m = sim.metrics();
  m.wall_ms = ms_since(start);
  return m;
}

std::vector<EpisodeMetrics> run_episodes(std::vector<Simulator>& sims, BatchPolicy& policy, std::span<const uint64_t> seeds,
                                         const OnBatchStep& on_step) {
  // Each episode is charged what was spent on it: stepping its own simulator,
  // and its policy time as the policy reports it (per-episode solvers), else an
  // equal share of every shared call it was part of (one forward pass for
  // all). The batch's elapsed time would charge a fast episode for its slow
  // neighbours.
  std::vector<const Simulator*> views;
  for (auto& s : sims) views.push_back(&s);
  std::vector<double> shared_ms(sims.size(), 0.0), step_ms(sims.size(), 0.0);
  auto t0 = Clock::now();
  policy.reset(views, seeds);
  if (!sims.empty()) {
    const double share = ms_since(t0) / static_cast<double>(sims.size());
    for (double& s : shared_ms) s += share;
  }
  std::vector<EpisodeMetrics> out(sims.size());
  std::vector<int> slots;
  std::vector<std::vector<Action>> actions;
  auto finish = [&](size_t i) {
    out[i] = sims[i].metrics();
    const double own = policy.episode_policy_ms(static_cast<int>(i));
    out[i].wall_ms = (own >= 0 ? own : shared_ms[i]) + step_ms[i];
  };
  for (size_t i = 0; i < sims.size(); ++i)
    if (sims[i].done()) finish(i);
  for (int step = 1;; ++step) {
    slots.clear();
    for (size_t i = 0; i < sims.size(); ++i)
      if (!sims[i].done()) slots.push_back(static_cast<int>(i));
    if (slots.empty()) break;
    actions.resize(slots.size());
    for (size_t k = 0; k < slots.size(); ++k) actions[k].assign(sims[slots[k]].num_agents(), kWait);
    t0 = Clock::now();
    policy.act(views, slots, actions);
    const double share = ms_since(t0) / static_cast<double>(slots.size());
    for (int i : slots) shared_ms[i] += share;
    for (size_t k = 0; k < slots.size(); ++k) {
      t0 = Clock::now();
      sims[slots[k]].step(actions[k]);
      step_ms[slots[k]] += ms_since(t0);
      if (sims[slots[k]].done()) finish(slots[k]);
    }
    if (on_step) {
      size_t running = 0;
      for (int i : slots) running += sims[i].done() ? 0 : 1;
      on_step({step, running, sims.size() - running});
    }
  }
  return out;
}

}  // namespace mapfw
