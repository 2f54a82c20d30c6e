#pragma once
// The specs and maps of the jobs a worker has leased shards of, checked once per job:
// the coordinator validated them, but a worker runs what arrives over the wire, so the
// same checks here keep a compromised or buggy coordinator from making it spin or allocate.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "mapfw/proto/job_spec.hpp"
#include "mapfw/v1/service.pb.h"

namespace mapfw::worker {

struct CachedJob {
  v1::JobSpec spec;  // after proto::with_defaults
  proto::JobMaps maps;
};

class JobCache {
 public:
  // The job of `lease` (from its spec the first time; later leases of a known job carry
  // none), with the lease's episode range checked against it. Throws on a bad spec or range.
  std::shared_ptr<const CachedJob> of(const v1::ShardLease& lease);
  // The jobs known, so the coordinator can leave their specs out of the next lease.
  std::vector<int64_t> known() const;

 private:
  mutable std::mutex mutex_;
  std::map<int64_t, std::shared_ptr<const CachedJob>> jobs_;
};

}  // namespace mapfw::worker
