#include "mapfw/client/episode_rows.hpp"

#include <algorithm>
#include <cstdlib>
#include <tuple>

#include "mapfw/proto/job_spec.hpp"

namespace mapfw::client {

eval::EpisodeRecord to_episode_record(const v1::EpisodeRow& row, int max_steps) {
  eval::EpisodeRecord e;
  e.solver = row.solver();
  e.model_hash = row.model_hash();
  e.map_name = row.map_name();
  e.map_hash = row.map_hash().empty() ? 0 : std::strtoull(row.map_hash().c_str(), nullptr, 16);  // core's hash_hex
  e.agents = row.agents();
  e.seed = row.seed();
  e.max_steps = max_steps;
  // A row from a worker built before the field existed: the old scheme.
  e.instance_scheme = row.instance_scheme().empty() ? kLegacyInstanceScheme : row.instance_scheme();
  e.metrics.csr = row.csr();
  e.metrics.isr = row.isr();
  e.metrics.soc = row.soc();
  e.metrics.makespan = row.makespan();
  e.metrics.steps = row.steps();
  e.metrics.wall_ms = row.wall_ms();
  return e;
}

eval::SuiteRecord to_result_row(const v1::EpisodeRow& row, const std::string& suite, int max_steps) {
  return {suite, row.family(), to_episode_record(row, max_steps)};
}

std::vector<v1::EpisodeRow> in_eval_order(const v1::JobSpec& spec, std::vector<v1::EpisodeRow> rows) {
  if (spec.agents_size() == 0 || spec.seeds_size() == 0) return rows;  // such a spec has no episodes to order
  // Each row's place in the job's episode grid, ordered solver, agents, map, seed.
  auto key = [&](const v1::EpisodeRow& r) {
    const EpisodePlace p = service::episode_place(spec, r.episode_index());
    return std::make_tuple(p.solver, p.agent, p.map, p.seed);
  };
  std::stable_sort(rows.begin(), rows.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
  return rows;
}

}  // namespace mapfw::client
