// mapfw status [JOB]: one job's progress (shards, episodes, rate, ETA, errors),
// or every job when no id is given.
#include <google/protobuf/util/json_util.h>

#include <iostream>
#include <memory>

#include "command_registry.hpp"
#include "service_cli.hpp"

namespace {

struct Options {
  mapfw::app::service_cli::Connection connection;
  std::string job;
  bool json = false;
};

std::string to_json(const google::protobuf::Message& m) {
  std::string out;
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  (void)google::protobuf::util::MessageToJsonString(m, &out, options);
  return out;
}

void run(const Options& o) {
  namespace sc = mapfw::app::service_cli;
  auto client = sc::connect(o.connection);
  sc::with_rpc_errors([&] {
    if (o.job.empty()) {
      const auto jobs = client.list(100);
      if (o.json) {
        mapfw::v1::ListJobsReply reply;
        for (const auto& j : jobs) *reply.add_jobs() = j;
        std::cout << to_json(reply) << "\n";
        return;
      }
      if (jobs.empty()) std::cout << "no jobs\n";
      for (const auto& j : jobs)
        std::cout << sc::progress_line(j) << "  " << mapfw::proto::job_kind_name(j.kind()) << " '" << j.name() << "'\n";
      return;
    }
    const auto s = client.get(sc::parse_job_id(o.job));
    if (o.json) {
      std::cout << to_json(s) << "\n";
      return;
    }
    std::cout << sc::progress_line(s) << "\n";
    if (s.shard_files() > 0) std::cout << "shard files stored: " << s.shard_files() << "\n";
    for (const auto& e : s.errors()) std::cout << "  error: " << e << "\n";
  });
}

const bool registered = mapfw::app::register_command({"status", [](CLI::App& root) {
  auto o = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("status", "Show a job's progress (shards, episodes, rate, ETA) or list all jobs");
  mapfw::app::service_cli::add_connection_options(cmd, o->connection);
  cmd->add_option("JOB", o->job, "job id (omit to list jobs)");
  cmd->add_flag("--json", o->json, "print the status as JSON");
  cmd->callback([o] { run(*o); });
}, 63});

}  // namespace
