// mapfw work: a worker. Leases shards from the coordinator, runs them, streams
// the results back; SIGTERM gives the current leases back and exits 0.
#include <sys/prctl.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <ctime>
#include <iostream>
#include <memory>
#include <mutex>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/worker/worker.hpp"
#include "service_cli.hpp"

namespace {

struct Options {
  mapfw::app::service_cli::Connection connection;
  int threads = 1, pause_ms = 0;
  int parent_pid = 0;
  int64_t max_model_bytes = mapfw::worker::WorkerOptions{}.max_model_bytes;
  std::string name, cache_dir;
  bool quiet = false;
};

void run(const Options& o) {
  namespace sc = mapfw::app::service_cli;
  mapfw::worker::WorkerOptions wo;
  wo.coordinator = o.connection.coordinator;
  wo.token = sc::token_or_fail(o.connection.token_file);
  wo.tls.ca_file = o.connection.tls_ca;
  wo.threads = o.threads;
  wo.name = o.name;
  wo.cache_dir = o.cache_dir;
  wo.max_model_bytes = o.max_model_bytes;
  wo.pause_ms = o.pause_ms;
  wo.rpc_timeout_ms = o.connection.timeout_ms;
  static std::mutex log_mutex;
  if (!o.quiet)
    wo.log = [](const std::string& line) {
      const std::time_t now = std::time(nullptr);
      char stamp[32];
      std::strftime(stamp, sizeof(stamp), "%H:%M:%S", std::localtime(&now));
      std::lock_guard lock(log_mutex);
      std::cerr << stamp << " mapfw work: " << line << std::endl;
    };
  // Signals are blocked before gRPC starts any thread, then handled on one thread.
  struct Holder {
    std::mutex mutex;
    std::shared_ptr<mapfw::worker::Worker> worker;
    bool stop_requested = false;
  };
  auto holder = std::make_shared<Holder>();
  sc::on_termination([holder] {
    std::lock_guard lock(holder->mutex);
    holder->stop_requested = true;
    if (holder->worker) holder->worker->stop();
  });
  if (o.parent_pid > 0) {
    // Embedded mode: a coordinator that dies (even by SIGKILL) must not leave
    // its workers retrying forever. The kernel sends SIGTERM when the parent
    // goes; one that is gone already is noticed here.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != o.parent_pid) kill(getpid(), SIGTERM);
  }
  auto worker = std::make_shared<mapfw::worker::Worker>(wo);
  {
    std::lock_guard lock(holder->mutex);
    holder->worker = worker;
    if (holder->stop_requested) worker->stop();
  }
  try {
    worker->run();
  } catch (const std::runtime_error& e) {
    throw mapfw::app::CommandFailed(e.what(), mapfw::ExitCode::Refused);
  }
  const auto s = worker->stats();
  std::cerr << "mapfw work: stopped after " << s.shards_completed << " shard(s), " << s.episodes << " episode(s), "
            << s.duplicates << " duplicate(s), " << s.failures << " failure(s), " << s.given_back << " given back"
            << std::endl;
}

const bool registered = mapfw::app::register_command({"work", [](CLI::App& root) {
  auto o = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("work", "Run a worker: lease shards from a coordinator and run them");
  mapfw::app::service_cli::add_connection_options(cmd, o->connection);
  cmd->add_option("--threads", o->threads, "shards run at once")->check(mapfw::app::positive_number());
  cmd->add_option("--name", o->name, "name shown by the coordinator (default host:pid)");
  cmd->add_option("--cache-dir", o->cache_dir, "where fetched models are kept (default: $TMPDIR/mapfw-worker-cache)");
  cmd->add_option("--max-model-bytes", o->max_model_bytes,
                  "largest model fetched from the coordinator (a larger one fails its shard, and nothing is kept)")
      ->capture_default_str()->check(mapfw::app::positive_number());
  cmd->add_option("--pause-ms", o->pause_ms, "sleep after each episode (emulates a slow solver for demos and fault drills)");
  cmd->add_flag("--quiet", o->quiet, "no log lines");
  cmd->add_option("--parent-pid", o->parent_pid, "stop (giving leases back) when this parent process exits (embedded mode)")
      ->check(mapfw::app::positive_number());
  cmd->callback([o] { run(*o); });
}, 61});

}  // namespace
