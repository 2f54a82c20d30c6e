#include "mapfw/client/eval_job.hpp"

#include <sstream>

#include "mapfw/core/map_io.hpp"

namespace mapfw::client {

v1::JobSpec make_eval_spec(const EvalJob& job) {
  v1::JobSpec spec;
  spec.set_spec_version(1);
  spec.set_kind(v1::EVAL);
  spec.set_name(job.name);
  auto* files = spec.mutable_instances()->mutable_files();
  files->set_family(job.family);
  std::ostringstream yaml;
  write_maps_yaml(job.maps, yaml);
  auto* file = files->add_maps();
  file->set_name("maps.yaml");
  file->set_content(yaml.str());
  for (int a : job.agents) spec.add_agents(a);
  for (uint64_t s : job.seeds) spec.add_seeds(s);
  for (const auto& name : job.solvers) spec.add_solvers()->set_name(name);
  spec.set_time_limit_ms(job.time_limit_ms);
  spec.set_precision(job.precision);
  spec.set_horizon(job.horizon);
  spec.set_on_target_finish(job.finish);
  spec.set_shard_size(job.shard_size);
  return spec;
}

}  // namespace mapfw::client
