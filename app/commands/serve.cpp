// mapfw serve: the coordinator (gRPC Jobs + Work services, SQLite state,
// Prometheus metrics, grpc.health.v1). Runs until SIGTERM/SIGINT, then drains:
// health NOT_SERVING and no new leases for --drain-ms while results still land.
#include <chrono>
#include <iostream>
#include <memory>
#include <thread>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/server/server.hpp"
#include "service_cli.hpp"

namespace {

struct Options {
  std::string db, bind = "127.0.0.1", metrics_bind = "127.0.0.1", token_file, metrics_token_file, tls_cert, tls_key;
  int port = 50051, metrics_port = 9464;
  bool no_metrics = false;
  int lease_ms = 30000, heartbeat_ms = 5000;
  int drain_ms = 0;
  mapfw::server::ServerOptions bounds;  // the bounds on what one token holder can queue, watch and upload
};

void run(const Options& o) {
  namespace sc = mapfw::app::service_cli;
  mapfw::server::ServerOptions so;
  so.db_path = o.db;
  so.address = o.bind + ":" + std::to_string(o.port);
  if (!o.no_metrics) so.metrics_address = o.metrics_bind + ":" + std::to_string(o.metrics_port);
  so.token = sc::token_or_fail(o.token_file);
  if (!o.metrics_token_file.empty()) so.metrics_token = sc::token_or_fail(o.metrics_token_file);
  so.tls.cert_file = o.tls_cert;
  so.tls.key_file = o.tls_key;
  so.lease_ms = o.lease_ms;
  so.max_queued_jobs = o.bounds.max_queued_jobs;
  so.max_queued_shards = o.bounds.max_queued_shards;
  so.max_watchers_per_job = o.bounds.max_watchers_per_job;
  so.max_watchers_per_client = o.bounds.max_watchers_per_client;
  so.max_concurrent_uploads = o.bounds.max_concurrent_uploads;
  so.max_model_bytes = o.bounds.max_model_bytes;
  so.store_read_connections = o.bounds.store_read_connections;
  so.heartbeat_ms = o.heartbeat_ms;
  so.solver_known = [](const std::string& name) { return mapfw::eval::solver_exists(name); };
  so.solver_model_problem = mapfw::eval::solver_model_problem;
  // Signals are blocked before gRPC starts its threads, then handled on one thread.
  std::unique_ptr<mapfw::server::Server> server;
  std::mutex mutex;
  bool stop_requested = false;
  const int drain_ms = o.drain_ms;
  // The lock only guards `server` itself: after shutdown() returns, run() may
  // end (and its locals go) at once, so the signal thread touches none of them then.
  sc::on_termination([&, drain_ms] {
    mapfw::server::Server* s = nullptr;
    {
      std::lock_guard lock(mutex);
      stop_requested = true;
      s = server.get();
    }
    if (!s) return;
    if (drain_ms > 0) {
      s->drain();
      std::cout << "mapfw serve: draining for " << drain_ms << " ms (health NOT_SERVING, no new leases)" << std::endl;
      std::this_thread::sleep_for(std::chrono::milliseconds(drain_ms));
    }
    s->shutdown();
  });
  {
    auto created = std::make_unique<mapfw::server::Server>(so);
    std::lock_guard lock(mutex);
    server = std::move(created);
    if (stop_requested) server->shutdown();
  }
  std::cout << "mapfw serve: listening on " << o.bind << ":" << server->port();
  if (!o.no_metrics)
    std::cout << ", metrics on http://" << o.metrics_bind << ":" << server->metrics_port() << "/metrics"
              << (o.metrics_token_file.empty() ? "" : " (basic auth)");
  std::cout << ", database " << o.db << (o.tls_cert.empty() ? "" : ", TLS") << std::endl;
  server->wait();
  server->shutdown();
  std::cout << "mapfw serve: stopped" << std::endl;
}

const bool registered = mapfw::app::register_command({"serve", [](CLI::App& root) {
  auto o = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("serve", "Run the coordinator: hands out shards to workers, stores results in SQLite");
  cmd->add_option("--db", o->db, "SQLite file holding jobs, shards and results (created if missing)")->required();
  cmd->add_option("--port", o->port, "gRPC port (0: pick a free one, printed)");
  cmd->add_option("--bind", o->bind, "address to listen on (0.0.0.0 inside a container)");
  cmd->add_option("--metrics-port", o->metrics_port, "Prometheus /metrics port (0: pick a free one)");
  cmd->add_option("--metrics-bind", o->metrics_bind,
                  "address the /metrics endpoint listens on (default loopback; 0.0.0.0 for a scraper elsewhere)");
  cmd->add_option("--metrics-token-file", o->metrics_token_file,
                  "file holding a token every scrape must send as its HTTP basic-auth password");
  cmd->add_flag("--no-metrics", o->no_metrics, "no Prometheus endpoint");
  cmd->add_option("--token-file", o->token_file, "file holding the bearer token every call must carry (else $MAPFW_TOKEN)");
  cmd->add_option("--tls-cert", o->tls_cert, "PEM certificate: serve TLS");
  cmd->add_option("--tls-key", o->tls_key, "PEM private key of --tls-cert");
  cmd->add_option("--lease-ms", o->lease_ms, "a lease not renewed for this long returns its shard to the queue")
      ->check(mapfw::app::positive_number());
  cmd->add_option("--heartbeat-ms", o->heartbeat_ms, "heartbeat interval the workers are told to use")
      ->check(mapfw::app::positive_number());
  cmd->add_option("--drain-ms", o->drain_ms,
                  "on SIGTERM, report NOT_SERVING and hand out no new leases for this long before stopping, "
                  "so results in flight still land (0: stop at once)")
      ->check(mapfw::app::non_negative_number());
  auto& b = o->bounds;
  cmd->add_option("--max-queued-jobs", b.max_queued_jobs, "jobs queued or running at once; SubmitJob beyond is refused")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--max-queued-shards", b.max_queued_shards, "unfinished shards of all jobs; SubmitJob beyond is refused")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--max-watchers-per-job", b.max_watchers_per_job, "WatchJob streams on one job at once")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--max-watchers-per-client", b.max_watchers_per_client, "WatchJob streams of one client connection")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--max-concurrent-uploads", b.max_concurrent_uploads, "model uploads at once (the others wait)")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--max-model-bytes", b.max_model_bytes, "largest model upload accepted")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--read-connections", b.store_read_connections,
                  "read-only SQLite connections for the read calls (status, lists, results, model fetches, metrics), "
                  "so none waits behind a write; 0: reads share the writer's connection")
      ->capture_default_str()->check(CLI::Range(0, 64));
  cmd->callback([o] { run(*o); });
}, 60});

}  // namespace
