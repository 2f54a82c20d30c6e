// On-policy rows: the policy's rollout of a batch of instances, with the states
// the probes and labels start from.
#include <stdexcept>

#include "mapfw/tokens/ddg.hpp"

namespace mapfw::tokens {

std::vector<Rollout> rollout_episodes(const std::vector<const Grid*>& grids, const std::vector<Instance>& instances,
                                      const std::vector<uint64_t>& seeds, BatchPolicy& policy, const DdgOptions& options) {
  const size_t n = instances.size();
  if (grids.size() != n || seeds.size() != n) throw std::invalid_argument("rollout: one grid and one seed per instance");
  std::vector<Simulator> sims;
  std::vector<ObservationEncoder> encoders;
  sims.reserve(n);
  encoders.reserve(n);
  // One cache per map, carried by its episodes' simulators (to the policy, and to the expert
  // that labels their states later) and read by their encoders.
  DistanceCaches distances;
  for (size_t i = 0; i < n; ++i) {
    sims.emplace_back(*grids[i], instances[i], SimConfig{OnTarget::Nothing, options.horizon + options.label_steps},
                      distances.of(*grids[i]));
    encoders.emplace_back(sims.back().distances_or_new());
    encoders.back().reset(sims.back());
  }
  std::vector<Rollout> out(n);
  const auto keep = [&](size_t i) { out[i].states.push_back({sims[i], encoders[i]}); };
  std::vector<const Simulator*> ptrs;
  for (const Simulator& s : sims) ptrs.push_back(&s);
  policy.reset(ptrs, seeds);
  for (size_t i = 0; i < n; ++i) keep(i);

  std::vector<int> slots;
  std::vector<std::vector<Action>> actions;
  for (int t = 0; t < options.horizon; ++t) {
    slots.clear();
    for (size_t i = 0; i < n; ++i)
      if (!sims[i].all_on_goal()) slots.push_back(static_cast<int>(i));
    if (slots.empty()) break;
    actions.resize(slots.size());
    policy.act(ptrs, slots, actions);
    for (size_t k = 0; k < slots.size(); ++k) {
      const size_t i = static_cast<size_t>(slots[k]);
      sims[i].step(actions[k]);
      encoders[i].step(sims[i]);
      const int now = sims[i].t();
      if (now % options.probe_every == 0 || sims[i].all_on_goal() || now == options.horizon) keep(i);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    out[i].solved = sims[i].all_on_goal();
    out[i].steps = sims[i].t();
  }
  return out;
}

}  // namespace mapfw::tokens
