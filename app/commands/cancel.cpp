// mapfw cancel JOB: stop handing out a job's shards; workers holding one drop it
// at their next heartbeat. Results already stored stay.
#include <iostream>
#include <memory>

#include "command_registry.hpp"
#include "service_cli.hpp"

namespace {

struct Options {
  mapfw::app::service_cli::Connection connection;
  std::string job;
};

void run(const Options& o) {
  namespace sc = mapfw::app::service_cli;
  auto client = sc::connect(o.connection);
  sc::with_rpc_errors([&] {
    const auto s = client.cancel(sc::parse_job_id(o.job));
    std::cout << sc::progress_line(s) << "\n";
  });
}

const bool registered = mapfw::app::register_command({"cancel", [](CLI::App& root) {
  auto o = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("cancel", "Cancel a job (stored results stay)");
  mapfw::app::service_cli::add_connection_options(cmd, o->connection);
  cmd->add_option("JOB", o->job, "job id")->required();
  cmd->callback([o] { run(*o); });
}, 66});

}  // namespace
