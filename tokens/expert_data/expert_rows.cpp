// One expert episode -> rows: solve, validate, replay, encode.
#include <algorithm>
#include <stdexcept>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/solvers/solvers.hpp"
#include "mapfw/tokens/expert_data.hpp"
#include "mapfw/tokens/encoder.hpp"

namespace mapfw::tokens {

std::string instance_id(const std::string& map_name, int agents, uint64_t seed) {
  return map_name + "/a" + std::to_string(agents) + "/s" + std::to_string(seed);
}

std::string append_plan_rows(Simulator& sim, ObservationEncoder& enc, const Solution& plan, int steps,
                             uint32_t episode, ShardRows& out) {
  const Grid& grid = sim.grid();
  const int n = sim.num_agents();
  if (enc.t() != sim.t() || enc.num_agents() != n)
    throw std::logic_error("append_plan_rows: the encoder is not at the simulator's step");
  if (plan.empty() || plan.front() != sim.positions())
    return "the plan does not start at the simulator's positions";
  steps = std::min(steps, static_cast<int>(plan.size()) - 1);
  std::vector<uint8_t> cur(static_cast<size_t>(n) * kSeqLen), next(cur.size());
  enc.encode_all(cur);
  std::vector<Action> actions(n);
  out.reserve(out.size() + static_cast<size_t>(n) * std::max(steps, 0));
  for (int k = 0; k < steps && !sim.done(); ++k) {
    const int t = sim.t();
    for (int i = 0; i < n; ++i) actions[i] = static_cast<Action>(grid.action_between(plan[k][i], plan[k + 1][i]));
    const std::vector<Action>& executed = sim.step(actions);
    for (int i = 0; i < n; ++i)
      if (executed[i] != actions[i] || sim.positions()[i] != plan[k + 1][i])
        return "replay: the simulator reverted agent " + std::to_string(i) + "'s move at step " + std::to_string(t);
    enc.step(sim);
    enc.encode_all(next);
    for (int i = 0; i < n; ++i)
      out.add({cur.data() + static_cast<size_t>(i) * kSeqLen, kSeqLen},
              {next.data() + static_cast<size_t>(i) * kSeqLen, kSeqLen}, actions[i], episode,
              static_cast<uint16_t>(i), static_cast<uint16_t>(t));
    cur.swap(next);
  }
  return "";
}

namespace {

// rows_from_plan after the validation: for a plan known to be valid (a solver's, which
// finish_result has validated), so that no plan is validated twice.
EpisodeRows rows_from_valid_plan(const Grid& grid, const Instance& inst, const Solution& sol, int horizon,
                                 ShardEpisode meta, std::shared_ptr<DistanceCache> distances) {
  EpisodeRows out;
  out.episode = std::move(meta);
  const int plan_steps = static_cast<int>(sol.size()) - 1;
  if (plan_steps > horizon) {
    out.status = "plan of " + std::to_string(plan_steps) + " steps exceeds the horizon of " + std::to_string(horizon);
    return out;
  }
  Simulator sim(grid, inst, SimConfig{OnTarget::Nothing, horizon}, std::move(distances));
  ObservationEncoder enc(sim.distances_or_new());
  enc.reset(sim);
  out.status = append_plan_rows(sim, enc, sol, plan_steps, 0, out.rows);
  if (!out.status.empty()) {
    out.rows.clear();
    return out;
  }
  const int n = inst.size();
  const int t = sim.t();
  if (!sim.all_on_goal()) {
    out.status = "replay: not every agent is on its goal at the end (CSR 0)";
    out.rows.clear();
    return out;
  }
  out.episode.agents = static_cast<uint32_t>(n);
  out.episode.steps = static_cast<uint32_t>(t);
  out.episode.soc = sim.metrics().soc;
  out.status = "solved";
  return out;
}

}  // namespace

EpisodeRows rows_from_plan(const Grid& grid, const Instance& inst, const Solution& sol, int horizon,
                           ShardEpisode meta, std::shared_ptr<DistanceCache> distances) {
  const auto violations = validate_solution(grid, inst, sol, 1);
  if (!violations.empty()) {
    EpisodeRows out;
    out.episode = std::move(meta);
    out.status = "invalid plan: " + violations.front().message;
    return out;
  }
  return rows_from_valid_plan(grid, inst, sol, horizon, std::move(meta), std::move(distances));
}

EpisodeRows expert_episode(const MapSpec& map, int agents, uint64_t seed, int horizon, const ExpertOptions& expert,
                           DistanceCaches& distances) {
  ShardEpisode meta;
  meta.instance = instance_id(map.name, agents, seed);
  meta.map_name = map.name;
  meta.map_hash = map.grid.hash();
  meta.seed = seed;
  meta.agents = static_cast<uint32_t>(agents);
  EpisodeRows out;
  try {
    const Instance inst = make_instance(map, agents, seed);
    // The encoder reads the tables the solver computed.
    const std::shared_ptr<DistanceCache> cache = distances.of(map.grid);
    solvers::SolveOptions options;
    options.time_limit_ms = expert.time_ms;
    options.max_iterations = expert.max_iterations;
    options.seed = seed;
    options.threads = 1;
    const solvers::SolveResult result = solvers::solve_lacam(map.grid, inst, options, cache);
    if (!result.solved()) {
      out.episode = meta;
      out.status = "expert: " + result.status;
      out.expert_ms = result.time_total_ms;
      return out;
    }
    // solve_lacam has validated the plan (finish_result).
    out = rows_from_valid_plan(map.grid, inst, result.solution, horizon, meta, cache);
    out.expert_ms = result.time_total_ms;
  } catch (const std::exception& e) {
    out.episode = meta;
    out.status = std::string("error: ") + e.what();
  }
  return out;
}

}  // namespace mapfw::tokens
