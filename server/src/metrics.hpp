#pragma once
// The coordinator's Prometheus endpoint. Counters of events seen by this
// process plus gauges read from the store at every scrape (so they are right
// after a restart): shards by job and state, stored rows, success rate by
// job/family/solver/agents, worker count and heartbeat age, throughput.
#include <cstdint>
#include <memory>
#include <string>

#include "mapfw/storage/store.hpp"

namespace mapfw::server {

class CoordinatorMetrics {
 public:
  CoordinatorMetrics(storage::Store& store, int lease_ms);
  ~CoordinatorMetrics();
  // Starts the HTTP endpoint (GET /metrics); throws if it cannot bind. With a token,
  // a scrape must carry HTTP basic auth whose password is the token (any user name).
  void serve(const std::string& address, const std::string& token = "");
  int port() const;

  void rpc(const char* method);
  void unauthenticated(const char* method);
  void completion(const char* outcome);  // accepted, duplicate, rejected, truncated
  void episodes_stored(int64_t n);
  void leases_expired(int n);
  // Persistent counters (refused calls, dropped duplicates) are added up in memory and
  // written by flush_counters() (the reaper's period, shutdown): one write per period,
  // not one per refused call. Scrapes show the stored value plus what is pending.
  void count_persistent(const char* name, int64_t n = 1);
  void flush_counters();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mapfw::server
