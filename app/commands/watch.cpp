// mapfw watch JOB: follow a job until it ends (streamed updates); exit 0 when
// it is done, 7 when it failed or was cancelled.
#include <unistd.h>

#include <iostream>
#include <memory>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "service_cli.hpp"

namespace {

struct Options {
  mapfw::app::service_cli::Connection connection;
  std::string job;
  int interval_ms = 500;
};

void run(const Options& o) {
  namespace sc = mapfw::app::service_cli;
  auto client = sc::connect(o.connection);
  const bool tty = isatty(STDOUT_FILENO) != 0;
  mapfw::v1::JobStatus last;
  sc::with_rpc_errors([&] {
    last = client.watch(sc::parse_job_id(o.job), o.interval_ms, [&](const mapfw::v1::JobStatus& s) {
      // On a terminal the line is redrawn in place; in a log every update is a line.
      std::cout << (tty ? "\r\033[K" : "") << sc::progress_line(s) << (tty ? "" : "\n") << std::flush;
    });
  });
  if (tty) std::cout << "\n";
  for (const auto& e : last.errors()) std::cout << "  error: " << e << "\n";
  if (last.state() != mapfw::v1::DONE)
    throw mapfw::app::CommandFailed("job " + std::to_string(last.job_id()) + " ended " +
                                        mapfw::proto::job_state_name(last.state()), mapfw::ExitCode::JobNotDone);
}

const bool registered = mapfw::app::register_command({"watch", [](CLI::App& root) {
  auto o = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("watch", "Follow a job until it ends (exit 0 done, 7 failed/cancelled)");
  mapfw::app::service_cli::add_connection_options(cmd, o->connection);
  cmd->add_option("JOB", o->job, "job id")->required();
  cmd->add_option("--interval-ms", o->interval_ms, "at most one update per interval")->check(mapfw::app::positive_number());
  cmd->callback([o] { run(*o); });
}, 64});

}  // namespace
