#pragma once
// `mapfw eval` through the service: each family of the suite becomes one eval
// job (its maps sent with the job as a maps.yaml, every solver, the same
// agents, seeds, horizon and budget), run either by an embedded coordinator
// with N local `mapfw work` processes (--workers N) or by a running coordinator
// (--coordinator HOST:PORT). The rows come back as the same SuiteRecords, in
// the same order, as the in-process run, so eval prints and writes the same.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mapfw/eval/suite.hpp"

namespace mapfw::app {

struct EvalServiceOptions {
  int workers = 0;                  // > 0: embedded coordinator + this many worker processes
  std::string db;                   // embedded: keep the results here (else a temporary file)
  std::string coordinator;          // a running coordinator instead
  std::string token_file, tls_ca;   // its token (else $MAPFW_TOKEN) and CA
  int shard_size = 16;
  // Filled by eval from its own flags.
  std::string model;
  int time_limit_ms = 0;
  std::string precision;  // --precision: the jobs' spec field (empty: fp32)
  int worker_threads = 1;
  // Polled while the jobs run (Ctrl-C): embedded, the run's jobs are cancelled and the rows stored
  // so far come back; with --coordinator, the wait ends and the jobs keep running there.
  std::function<bool()> interrupted;
  bool enabled() const { return workers > 0 || !coordinator.empty(); }
};

void add_eval_service_options(CLI::App* cmd, EvalServiceOptions& options);

struct EvalServiceRun {
  std::vector<std::vector<eval::SuiteRecord>> families;  // one per suite family, in-process order
  std::string where;                                     // "<db> (jobs 1-3)" or "HOST:PORT (jobs ...)"
  std::vector<std::string> failures;                     // jobs that did not end done, with their errors
  bool interrupted = false;                              // options.interrupted ended the run early
  // Throws CommandFailed (exit 7) when a job failed or was cancelled.
  void throw_if_failed() const;
};

// Throws CommandFailed with the client's exit codes (3 unreachable, 4 token,
// 6 refused spec naming the field, 1 otherwise).
EvalServiceRun run_eval_through_service(const eval::Suite& suite, const std::vector<std::string>& solvers,
                                        const EvalServiceOptions& options);

}  // namespace mapfw::app
