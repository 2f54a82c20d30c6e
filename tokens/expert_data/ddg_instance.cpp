// On-policy rows of one instance: LaCAM* probes from the rollout's states, the
// divergent segments, and the expert's rows from their starting states.
#include <algorithm>
#include <limits>

#include "mapfw/core/rng.hpp"
#include "mapfw/solvers/solvers.hpp"
#include "mapfw/tokens/ddg.hpp"

namespace mapfw::tokens {

namespace {

// Tags of the LaCAM* seeds: a probe and a label from the same state search differently.
constexpr uint64_t kProbeTag = 0x9d0be;
constexpr uint64_t kLabelTag = 0x1abe1;

}  // namespace

DdgInstanceResult label_instance(const std::vector<RolloutState>& states, bool model_solved, uint64_t seed,
                                 const DdgOptions& options) {
  DdgInstanceResult r;
  r.model_solved = model_solved;
  if (states.empty()) return r;
  r.model_steps = states.back().sim.t();
  const auto budget_left = [&] { return options.instance_expert_ms - r.expert_ms; };
  // LaCAM* from the state of `sim` with at most `ms` (and the per-instance budget).
  const auto expert = [&](const Simulator& sim, double ms, uint64_t tag) {
    solvers::SolveOptions o;
    o.time_limit_ms = std::min(ms, budget_left());
    o.max_iterations = options.expert_iterations;
    o.seed = Rng::derive(Rng::derive(seed, tag), static_cast<uint64_t>(sim.t()));
    o.threads = 1;
    const Instance from{sim.positions(), sim.goals()};
    solvers::SolveResult res = solvers::solve_lacam(sim.grid(), from, o, sim.distances_or_new());
    r.expert_ms += res.time_total_ms;
    return res;
  };

  std::vector<Solution> probe_plans(states.size());
  for (size_t k = 0; k < states.size(); ++k) {
    const Simulator& sim = states[k].sim;
    r.probe_t.push_back(sim.t());
    if (sim.all_on_goal()) {
      r.probe_makespan.push_back(0);
      continue;
    }
    if (budget_left() <= 0) {
      r.budget_stopped = true;
      r.probe_makespan.push_back(-1);
      continue;
    }
    solvers::SolveResult res = expert(sim, options.probe_ms, kProbeTag);
    r.probe_makespan.push_back(res.solved() ? static_cast<int>(res.solution.size()) - 1 : -1);
    if (res.solved()) probe_plans[k] = std::move(res.solution);
  }

  r.divergences_found = static_cast<int>(
      find_divergences(r.probe_t, r.probe_makespan, model_solved, options.min_jump, std::numeric_limits<int>::max())
          .size());
  for (const Divergence& d : find_divergences(r.probe_t, r.probe_makespan, model_solved, options.min_jump,
                                              options.max_divergences, options.label_steps)) {
    const RolloutState& from = states[d.probe];
    Solution plan;
    if (options.label_ms <= options.probe_ms) {
      plan = probe_plans[d.probe];  // a label would be no stronger than the probe's own plan
      if (plan.empty()) continue;
    } else if (budget_left() <= 0) {
      r.budget_stopped = true;
      break;
    } else {
      solvers::SolveResult res = expert(from.sim, options.label_ms, kLabelTag);
      if (!res.solved()) {
        r.note = "label at t = " + std::to_string(from.sim.t()) + ": expert " + res.status;
        continue;
      }
      plan = std::move(res.solution);
    }
    r.divergence_t.push_back(from.sim.t());
    r.jumps.push_back(d.jump);
    Simulator sim = from.sim;
    ObservationEncoder encoder = from.encoder;
    if (std::string why = append_plan_rows(sim, encoder, plan, options.label_steps, 0, r.rows); !why.empty())
      r.note = "label at t = " + std::to_string(from.sim.t()) + ": " + why;
    r.plans.push_back(std::move(plan));
  }
  return r;
}

}  // namespace mapfw::tokens
