#include "mapfw/worker/job_cache.hpp"

#include <stdexcept>

#include "mapfw/eval/solver_registry.hpp"

namespace mapfw::worker {

std::shared_ptr<const CachedJob> JobCache::of(const v1::ShardLease& lease) {
  std::lock_guard lock(mutex_);
  auto it = jobs_.find(lease.shard().job_id());
  if (it == jobs_.end()) {
    if (!lease.has_spec()) throw std::runtime_error("coordinator sent no spec for an unknown job");
    auto job = std::make_shared<CachedJob>();
    job->spec = proto::with_defaults(lease.spec());  // a job stored by an older coordinator too
    job->maps = proto::validate_job_spec(job->spec, eval::solver_exists);
    // Only a job that passed is known: one refused stays unknown, so its next lease brings the spec again.
    it = jobs_.emplace(lease.shard().job_id(), std::move(job)).first;
  }
  const CachedJob& job = *it->second;
  proto::check_episode_range(job.spec, job.maps.maps.size(), lease.first_episode(), lease.episode_count());
  return it->second;
}

std::vector<int64_t> JobCache::known() const {
  std::lock_guard lock(mutex_);
  std::vector<int64_t> out;
  for (const auto& [job_id, job] : jobs_) out.push_back(job_id);
  return out;
}

}  // namespace mapfw::worker
