#pragma once
// A worker process: registers with the coordinator, runs `threads` lease loops
// (one shard each at a time), heartbeats the leases it holds, streams results
// back, fetches models it lacks by content hash, reconnects with backoff when
// the coordinator is away, and on stop() gives its leases back.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "mapfw/proto/security.hpp"

namespace mapfw::worker {

struct WorkerOptions {
  std::string coordinator;  // host:port
  std::string token;
  proto::TlsFiles tls;
  int threads = 1;
  std::string name;       // shown by the coordinator (default: host name and pid)
  std::string cache_dir;  // models fetched from the coordinator (default: $TMPDIR/mapfw-worker-cache)
  // A fetch that goes past this is cancelled and its partial file removed: a hostile or
  // broken coordinator cannot fill the worker's disk.
  int64_t max_model_bytes = int64_t{1} << 30;
  int pause_ms = 0;       // sleep after each episode (emulates slow solvers in demos and fault drills)
  int max_backoff_ms = 3000;
  int rpc_timeout_ms = 10000;
  std::function<void(const std::string&)> log;  // one line per event (default: silent)
};

struct WorkerStats {
  int64_t shards_completed = 0;
  int64_t episodes = 0;
  int64_t duplicates = 0;  // results the coordinator already had
  int64_t failures = 0;
  int64_t given_back = 0;
};

class Worker {
 public:
  explicit Worker(WorkerOptions options);
  ~Worker();
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  // Works until stop(). Returns 0 after a clean stop; throws std::runtime_error
  // on a fatal refusal (wrong token, protocol mismatch) instead of retrying it.
  int run();
  // Thread-safe; a signal handler should call it from a normal thread.
  void stop();
  WorkerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mapfw::worker
