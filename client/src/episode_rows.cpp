#include "mapfw/client/episode_rows.hpp"

#include <algorithm>
#include <tuple>

#include "mapfw/proto/job_spec.hpp"

namespace mapfw::client {

std::vector<v1::EpisodeRow> in_eval_order(const v1::JobSpec& spec, std::vector<v1::EpisodeRow> rows) {
  if (spec.agents_size() == 0 || spec.seeds_size() == 0) return rows;  // such a spec has no episodes to order
  // Each row's place in the job's episode grid, ordered solver, agents, map, seed.
  auto key = [&](const v1::EpisodeRow& r) {
    const EpisodePlace p = proto::episode_place(spec, r.episode_index());
    return std::make_tuple(p.solver, p.agent, p.map, p.seed);
  };
  std::stable_sort(rows.begin(), rows.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
  return rows;
}

}  // namespace mapfw::client
