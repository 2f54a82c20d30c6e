#pragma once
// The shards a worker holds right now. Heartbeats list them; the coordinator's `lost`
// replies and stop() abort them. A Lease is held for the scope of the work on its shard
// and leaves the set when it goes out of scope, whichever way that work ends (a scope
// guard, so no exit path can leave a finished shard in the heartbeats).
#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "mapfw/v1/service.pb.h"

namespace mapfw::worker {

// "job/shard/attempt": one lease of one shard, in the set and in log lines.
std::string lease_key(const v1::ShardRef& ref);

class LeaseSet {
 public:
  class Lease {
   public:
    Lease(LeaseSet& set, const v1::ShardRef& ref);
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;

    const v1::ShardRef& ref() const { return ref_; }
    const std::string& key() const { return key_; }
    // Set when the work should stop between episodes: the lease was lost or the worker stops.
    const std::atomic<bool>* abort_flag() const { return &abort_; }
    // The coordinator gave the shard to another worker: the result is dropped, not sent.
    bool lost() const { return lost_; }

   private:
    friend class LeaseSet;
    LeaseSet& set_;
    v1::ShardRef ref_;
    std::string key_;
    std::atomic<bool> abort_{false};
    std::atomic<bool> lost_{false};
  };

  // Every lease held, for a heartbeat.
  std::vector<v1::ShardRef> refs() const;
  // The leases the coordinator says this worker no longer holds: aborted and marked lost.
  void mark_lost(const google::protobuf::RepeatedPtrField<v1::ShardRef>& refs);
  // Aborts every lease held, and every lease taken after this call.
  void abort_all();

 private:
  mutable std::mutex mutex_;
  std::map<std::string, Lease*> held_;
  bool aborting_ = false;
};

}  // namespace mapfw::worker
