// mapfw results JOB: the success-rate table per family x solver x agents, or
// the raw episode rows as CSV/JSON.
#include <fstream>
#include <iostream>
#include <memory>

#include "command_registry.hpp"
#include "mapfw/client/results_table.hpp"
#include "mapfw/proto/episode_row.hpp"
#include "mapfw/report/results.hpp"
#include "service_cli.hpp"

namespace {

// The rows as the results module's records, summarised by the report layer (as `mapfw report`
// does), families by name; a job that is not done with every episode has its families marked
// (client::partial_job_mark) in the table, CSV and JSON alike.
std::vector<mapfw::report::FamilySummary> summaries(const std::vector<mapfw::v1::EpisodeRow>& rows,
                                                    const std::string& mark) {
  auto records = mapfw::proto::to_suite_records(rows, "", 0);
  for (auto& r : records) r.family += mark;
  return mapfw::report::summarize_by_family(records);
}

struct Options {
  mapfw::app::service_cli::Connection connection;
  std::string job, format = "table", output;
  bool summary = false;
};

void run(const Options& o) {
  namespace sc = mapfw::app::service_cli;
  namespace mc = mapfw::client;
  auto client = sc::connect(o.connection);
  std::vector<mapfw::v1::EpisodeRow> rows;
  const int64_t id = sc::parse_job_id(o.job);
  mapfw::v1::JobStatus status;
  sc::with_rpc_errors([&] {
    status = client.get(id);
    rows = client.results(id);
  });
  const std::string mark = mc::partial_job_mark(status);
  std::string text;
  if (o.format == "table") text = mapfw::report::summary_table(summaries(rows, mark));
  else if (o.format == "csv") text = o.summary ? mapfw::report::summary_csv(summaries(rows, mark)) : mc::rows_csv(rows);
  else text = o.summary ? mapfw::report::summary_json(summaries(rows, mark)) : mc::rows_json(rows);
  if (o.output.empty()) {
    std::cout << text;
  } else {
    std::ofstream out(o.output);
    out << text;
    if (!out) throw mapfw::app::CommandFailed(o.output + ": cannot write", mapfw::ExitCode::Failed);
  }
  std::cerr << "job " << id << ": " << rows.size() << " episode row(s)" << mark << "\n" << mc::model_name_warning(rows);
}

const bool registered = mapfw::app::register_command({"results", [](CLI::App& root) {
  auto o = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("results", "A job's results: success-rate table, or raw rows as CSV/JSON");
  mapfw::app::service_cli::add_connection_options(cmd, o->connection);
  cmd->add_option("JOB", o->job, "job id")->required();
  cmd->add_option("--format", o->format, "table (per family x solver x agents), csv or json (raw rows)")
      ->check(CLI::IsMember({"table", "csv", "json"}));
  cmd->add_flag("--summary", o->summary, "csv/json: the per-group table instead of raw rows");
  cmd->add_option("-o,--output", o->output, "write to a file instead of stdout");
  cmd->callback([o] { run(*o); });
}, 65});

}  // namespace
