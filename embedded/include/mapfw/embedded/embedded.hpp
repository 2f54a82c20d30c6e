#pragma once
// Embedded mode (`mapfw eval ... --workers N`): a coordinator in this process on
// loopback, N `mapfw work` processes, one job, its rows, then everything shut
// down. The SQLite file stays (a temporary one unless db_path is given), so a
// run can be queried or resumed like any served job. (Library mapfw_embedded:
// the client library, a thin client of the protocol, holds no server.)
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mapfw/client/job_runner.hpp"
#include "mapfw/v1/service.pb.h"

namespace mapfw::embedded {

struct EmbeddedOptions {
  int workers = 2;              // worker processes
  int worker_threads = 1;       // shards each worker runs at once
  std::string db_path;          // empty: a fresh file in the temporary directory
  std::string worker_program;   // the `mapfw` binary (default: this process's executable)
  int lease_ms = 20000;
  int heartbeat_ms = 2000;
  std::string model_path;       // uploaded first; its hash goes to every mapfw-* solver
  // Progress (called on every status change of any job, with all their statuses).
  std::function<void(const std::vector<v1::JobStatus>&)> progress;
  // Solver names the coordinator accepts (default: the eval layer's registry).
  std::function<bool(const std::string&)> solver_known;
  // Polled while the jobs run: true (e.g. Ctrl-C) cancels this run's jobs, so that they are not
  // left queued in db_path for the next run to take up unannounced; the rows stored so far stay.
  std::function<bool()> interrupted;
  // Called before the workers start with the unfinished jobs of earlier runs in db_path (a run
  // that was killed): the workers take them up too, so the caller shows them.
  std::function<void(const std::vector<v1::JobStatus>&)> earlier_jobs;
};

// The parts of embedded mode, up until stop() or destruction: a coordinator on loopback in
// this process with its SQLite file (db_path, or a fresh temporary one) and a fresh token,
// handed to the worker processes in a private file. run_embedded runs jobs on one; the Python
// module keeps one up while a `with mapfw.embedded(...)` block runs (docs/python.md).
class LocalService {
 public:
  // Starts the coordinator (no workers yet). Throws std::runtime_error if it cannot.
  explicit LocalService(const EmbeddedOptions& options);
  ~LocalService();  // stop()
  LocalService(const LocalService&) = delete;
  LocalService& operator=(const LocalService&) = delete;

  const std::string& address() const;  // 127.0.0.1:PORT
  const std::string& token() const;
  const std::string& db_path() const;
  // Spawns options.workers `mapfw work` processes (options.worker_program, default: this
  // process's executable); their output goes to /dev/null.
  void start_workers();
  // Worker processes that have not exited.
  int workers_alive();
  // Workers sent SIGTERM (leases given back) and reaped, then the coordinator shut down.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct EmbeddedResult {
  std::string db_path;
  std::vector<client::JobOutcome> jobs;  // one per spec, in order (cancelled ones when interrupted)
  bool interrupted = false;              // options.interrupted said so: the unfinished jobs were cancelled
};

// Runs every spec as one job (all submitted at once, so the workers share one
// queue). Throws RpcError when a spec is refused (INVALID_ARGUMENT, the message
// names the field), std::runtime_error when a worker cannot start or every
// worker died before the jobs ended.
EmbeddedResult run_embedded(const std::vector<v1::JobSpec>& specs, const EmbeddedOptions& options = {});
inline EmbeddedResult run_embedded(const v1::JobSpec& spec, const EmbeddedOptions& options = {}) {
  return run_embedded(std::vector<v1::JobSpec>{spec}, options);
}

}  // namespace mapfw::embedded
