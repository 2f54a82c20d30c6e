#pragma once
// What the service commands (serve, work, submit, status, watch, results,
// cancel) share: connection options, token loading, mapping RPC failures to the
// documented exit codes, progress lines, and orderly shutdown on SIGTERM/SIGINT.
#include <pthread.h>
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/client/client.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/proto/security.hpp"

namespace mapfw::app::service_cli {

struct Connection {
  std::string coordinator = "127.0.0.1:50051";
  std::string token_file;
  std::string tls_ca;
  int timeout_ms = 15000;
};

inline void add_connection_options(CLI::App* cmd, Connection& c) {
  cmd->add_option("--coordinator", c.coordinator, "coordinator address HOST:PORT")->envname("MAPFW_COORDINATOR");
  cmd->add_option("--token-file", c.token_file, "file holding the bearer token (else $MAPFW_TOKEN)");
  cmd->add_option("--tls-ca", c.tls_ca, "root certificate: speak TLS and verify the coordinator with it");
  cmd->add_option("--timeout-ms", c.timeout_ms, "deadline of each call")->check(mapfw::app::positive_number());
}

inline std::string token_or_fail(const std::string& token_file) {
  try {
    if (const std::string warning = proto::token_file_warning(token_file); !warning.empty())
      std::cerr << "mapfw: " << warning << "\n";
    return proto::load_token(token_file);
  } catch (const std::exception& e) {
    throw CommandFailed(e.what(), ExitCode::Refused);
  }
}

inline client::Client connect(const Connection& c) {
  client::ClientOptions o;
  o.coordinator = c.coordinator;
  o.token = token_or_fail(c.token_file);
  o.tls.ca_file = c.tls_ca;
  o.timeout_ms = c.timeout_ms;
  return client::Client(o);
}

// Runs a client action; RPC failures become the documented exit codes.
template <class F>
void with_rpc_errors(F&& f) {
  try {
    f();
  } catch (const client::RpcError& e) {
    throw CommandFailed(e.what(), client::exit_code_for(e.code()));
  }
}

inline int64_t parse_job_id(const std::string& text) {
  if (const auto id = whole_int64(text); id && *id > 0) return *id;
  throw CommandFailed("JOB: '" + text + "' is not a job id", ExitCode::Usage);
}

// "[##########..........]  50.0%  shards 10/20 (3 leased, 0 failed)  episodes 500/1000  41.2 ep/s  ETA 12 s  running"
inline std::string progress_line(const v1::JobStatus& s) {
  const double fraction = s.episodes_total() > 0 ? static_cast<double>(s.episodes_done()) / s.episodes_total() : 0.0;
  const int width = 24, filled = static_cast<int>(fraction * width);
  std::string bar = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "]";
  char buf[320];
  std::string eta = "-";
  if (s.episodes_per_second() > 0 && !client::job_finished(s.state())) {
    const double seconds = (s.episodes_total() - s.episodes_done()) / s.episodes_per_second();
    eta = std::to_string(static_cast<long>(std::ceil(seconds))) + " s";
  }
  std::snprintf(buf, sizeof(buf), "job %lld %s %5.1f%%  shards %d/%d (%d leased, %d failed)  episodes %lld/%lld  %.1f ep/s  ETA %s  %s",
                static_cast<long long>(s.job_id()), bar.c_str(), 100.0 * fraction, s.shards_completed(), s.shards_total(),
                s.shards_leased(), s.shards_failed(), static_cast<long long>(s.episodes_done()),
                static_cast<long long>(s.episodes_total()), s.episodes_per_second(), eta.c_str(),
                proto::job_state_name(s.state()));
  return buf;
}

// Blocks SIGINT/SIGTERM in every thread created after this call and runs
// `on_signal` on a dedicated thread when one arrives (so it may take locks).
inline void on_termination(std::function<void()> on_signal) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set, on_signal = std::move(on_signal)]() mutable {
    int sig = 0;
    sigwait(&set, &sig);
    on_signal();
  }).detach();
}

}  // namespace mapfw::app::service_cli
