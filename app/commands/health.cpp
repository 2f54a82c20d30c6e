// mapfw health: asks a coordinator's standard health service whether it
// accepts work. The container probes use it (it speaks TLS where plain gRPC
// probes cannot); exit 0 only for SERVING.
#include <iostream>
#include <memory>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/client/health.hpp"
#include "service_cli.hpp"

namespace {

struct Options {
  mapfw::app::service_cli::Connection connection;
  bool quiet = false;
};

void run(const Options& o) {
  mapfw::proto::TlsFiles tls;
  tls.ca_file = o.connection.tls_ca;
  const auto answer = mapfw::client::check_health(o.connection.coordinator, tls, o.connection.timeout_ms);
  if (!answer.status.ok())
    throw mapfw::app::CommandFailed(o.connection.coordinator + ": health check failed: " + answer.status.error_message(),
                                    mapfw::client::exit_code_for(answer.status.error_code()));
  if (!o.quiet) std::cout << o.connection.coordinator << ": " << answer.serving << "\n";
  if (!answer.ok()) throw mapfw::app::CommandFailed(o.connection.coordinator + " is " + answer.serving + " (draining or starting)", mapfw::ExitCode::Failed);
}

const bool registered = mapfw::app::register_command({"health", [](CLI::App& root) {
  auto o = std::make_shared<Options>();
  auto* cmd = root.add_subcommand(
      "health", "Ask a coordinator's gRPC health service (grpc.health.v1) whether it accepts work; exit 0 only when SERVING");
  cmd->add_option("--coordinator", o->connection.coordinator, "coordinator address HOST:PORT")->envname("MAPFW_COORDINATOR");
  cmd->add_option("--tls-ca", o->connection.tls_ca, "root certificate: speak TLS and verify the coordinator with it");
  o->connection.timeout_ms = 2000;
  cmd->add_option("--timeout-ms", o->connection.timeout_ms, "deadline of the call")->check(mapfw::app::positive_number());
  cmd->add_flag("--quiet", o->quiet, "print nothing (exit code only)");
  cmd->callback([o] { run(*o); });
}, 67});

}  // namespace
