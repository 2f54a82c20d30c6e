#include "mapfw/proto/episode_row.hpp"

#include <cstdlib>
#include <stdexcept>

#include "mapfw/core/grid.hpp"

namespace mapfw::proto {

v1::EpisodeRow to_episode_row(const eval::SuiteRecord& record, int64_t episode_index, int32_t shard_index) {
  const eval::EpisodeRecord& e = record.episode;
  if (!e.error.empty()) throw std::invalid_argument("episode " + std::to_string(episode_index) + ": " + e.error);
  v1::EpisodeRow r;
  r.set_episode_index(episode_index);
  r.set_shard_index(shard_index);
  r.set_solver(e.solver);
  r.set_model_hash(e.model_hash);
  r.set_family(record.family);
  r.set_map_name(e.map_name);
  r.set_map_hash(hash_hex(e.map_hash));
  r.set_agents(e.agents);
  r.set_seed(e.seed);
  r.set_csr(e.metrics.csr);
  r.set_isr(e.metrics.isr);
  r.set_soc(e.metrics.soc);
  r.set_makespan(e.metrics.makespan);
  r.set_steps(e.metrics.steps);
  r.set_wall_ms(e.metrics.wall_ms);
  r.set_instance_scheme(e.instance_scheme);
  return r;
}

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

eval::SuiteRecord to_suite_record(const v1::EpisodeRow& row, const std::string& suite, int max_steps) {
  return {suite, row.family(), to_episode_record(row, max_steps)};
}

std::vector<eval::SuiteRecord> to_suite_records(const std::vector<v1::EpisodeRow>& rows, const std::string& suite,
                                                int max_steps) {
  std::vector<eval::SuiteRecord> records;
  records.reserve(rows.size());
  for (const auto& r : rows) records.push_back(to_suite_record(r, suite, max_steps));
  return records;
}

}  // namespace mapfw::proto
