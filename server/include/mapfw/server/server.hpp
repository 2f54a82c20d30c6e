#pragma once
// The coordinator: the Jobs service for users, the Work service for workers,
// the standard health service (grpc.health.v1, no token: probes carry none),
// a lease reaper, and a Prometheus pull endpoint, all over one SQLite store.
// Everything it knows is in the store, so a restarted coordinator on the same
// file carries on where the killed one stopped.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "mapfw/proto/security.hpp"

namespace mapfw::server {

struct ServerOptions {
  std::string db_path;
  std::string address = "127.0.0.1:0";  // port 0: pick a free one (see Server::port)
  std::string metrics_address;          // e.g. "127.0.0.1:9464"; empty: no metrics endpoint
  std::string metrics_token;            // when set, scrapes need HTTP basic auth with it as the password
  std::string token;                    // every RPC must carry it
  proto::TlsFiles tls;
  int lease_ms = 30000;                 // a lease not renewed for this long expires
  int heartbeat_ms = 5000;              // what workers are told to use
  int max_message_bytes = 16 << 20;     // bound on one request message
  int64_t max_model_bytes = int64_t{1} << 30;
  // What one token holder can make the coordinator hold (docs/service.md, "Bounds"): work
  // queued (jobs not finished, and their shards not finished; SubmitJob beyond either is
  // RESOURCE_EXHAUSTED), WatchJob streams at once per job and per client connection, and
  // model uploads at once (each streams to a file; more wait for a turn).
  int64_t max_queued_jobs = 1000;
  int64_t max_queued_shards = 10000000;
  int max_watchers_per_job = 64;
  int max_watchers_per_client = 16;
  int max_concurrent_uploads = 2;
  int64_t max_shard_file_bytes = int64_t{1} << 30;
  // Read-only SQLite connections for the read RPCs (GetJob, ListJobs, WatchJob, results, FetchModel,
  // metrics), so none waits behind a write (storage::StoreOptions; 0: reads share the writer's).
  int store_read_connections = 4;
  // Decides whether a solver name is runnable by the workers (empty: accept any name).
  std::function<bool(const std::string&)> solver_known;
  // Why a solver cannot run an uploaded model ("" when it can; e.g. Slow on a
  // model without a world head), checked at SubmitJob (empty: not checked).
  std::function<std::string(const std::string& solver, const std::string& model_bytes)> solver_model_problem;
};

class Server {
 public:
  // Opens the store, binds, starts serving; throws std::runtime_error if it cannot.
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const;
  int metrics_port() const;  // 0 without an endpoint
  // Blocks until shutdown() is called (from another thread or a signal handler thread).
  void wait();
  // Stops accepting work: no new leases, and the health service reports
  // NOT_SERVING (so a load balancer or Kubernetes takes the coordinator out of
  // rotation), while heartbeats, results and status calls are still served.
  void drain();
  bool draining() const;
  // drain(), then stop serving (in-flight calls get a short grace period).
  // Thread-safe; every caller returns once the server has stopped.
  void shutdown();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mapfw::server
