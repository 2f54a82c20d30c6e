#include "eval_service.hpp"

#include <unistd.h>

#include <iostream>

#include "cli_util.hpp"
#include "mapfw/client/eval_job.hpp"
#include "mapfw/client/episode_rows.hpp"
#include "mapfw/client/job_runner.hpp"
#include "mapfw/embedded/embedded.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/proto/episode_row.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "service_cli.hpp"

namespace mapfw::app {
namespace {

std::vector<v1::JobSpec> family_specs(const eval::Suite& suite, const std::vector<std::string>& solvers,
                                      const EvalServiceOptions& o) {
  std::vector<v1::JobSpec> specs;
  for (const auto& fam : suite.families) {
    client::EvalJob job;
    job.name = suite.name.empty() ? fam.name : suite.name;  // `mapfw report --db` shows it as the suite
    job.family = fam.name;
    job.maps = fam.maps;
    job.agents = fam.agents;
    job.seeds = fam.seeds;
    job.solvers = solvers;
    job.horizon = fam.sim.max_steps;
    job.finish = fam.sim.on_target == OnTarget::Finish;
    job.time_limit_ms = o.time_limit_ms;
    job.precision = o.precision;
    job.shard_size = o.shard_size;
    specs.push_back(client::make_eval_spec(job));
  }
  return specs;
}

// One line for all jobs: episodes done of all, shards, failures.
class JobsProgress {
 public:
  void operator()(const std::vector<v1::JobStatus>& statuses) {
    int64_t done = 0, total = 0;
    int shards = 0, shards_done = 0, failed = 0;
    double rate = 0;
    for (const auto& s : statuses) {
      done += s.episodes_done();
      total += s.episodes_total();
      shards += s.shards_total();
      shards_done += s.shards_completed();
      failed += s.shards_failed();
      rate += s.episodes_per_second();
    }
    char extra[200];
    std::snprintf(extra, sizeof extra, "shards %d/%d, %d failed, %.0f ep/s%s", shards_done, shards, failed, rate,
                  earlier_.c_str());
    line_.update(static_cast<size_t>(done), static_cast<size_t>(total), extra);
  }
  void finish() { line_.finish(); }
  // Jobs of earlier runs the same workers also run, shown on every line.
  void earlier_jobs(const std::vector<v1::JobStatus>& jobs) {
    int64_t left = 0;
    for (const auto& j : jobs) left += j.episodes_total() - j.episodes_done();
    earlier_ = ", +" + std::to_string(jobs.size()) + " earlier job(s) with " + std::to_string(left) + " episode(s) left";
  }

 private:
  std::string earlier_;
  ProgressLine line_{"service"};
};

std::string job_range(const std::vector<client::JobOutcome>& jobs) {
  if (jobs.empty()) return "no jobs";
  if (jobs.size() == 1) return "job " + std::to_string(jobs.front().job_id);
  return "jobs " + std::to_string(jobs.front().job_id) + "-" + std::to_string(jobs.back().job_id);
}

}  // namespace

void add_eval_service_options(CLI::App* cmd, EvalServiceOptions& o) {
  auto* workers = cmd->add_option("--workers", o.workers,
                                  "run through an embedded coordinator and N local worker processes on loopback")
                      ->check(mapfw::app::positive_number());
  cmd->add_option("--db", o.db, "with --workers: keep the results database here (default: a temporary file)")
      ->needs(workers);
  auto* coordinator = cmd->add_option("--coordinator", o.coordinator, "submit to a running coordinator HOST:PORT and wait")
                          ->excludes(workers);
  cmd->add_option("--token-file", o.token_file, "with --coordinator: file holding the bearer token (else $MAPFW_TOKEN)")
      ->needs(coordinator);
  cmd->add_option("--tls-ca", o.tls_ca, "with --coordinator: speak TLS, verifying the coordinator with this CA")
      ->needs(coordinator);
  cmd->add_option("--shard-size", o.shard_size, "with --workers/--coordinator: episodes per shard")
      ->check(mapfw::app::positive_number());
}

void EvalServiceRun::throw_if_failed() const {
  if (failures.empty()) return;
  std::string message;
  for (const auto& f : failures) message += (message.empty() ? "" : "; ") + f;
  throw CommandFailed(message, ExitCode::JobNotDone);
}

EvalServiceRun run_eval_through_service(const eval::Suite& suite, const std::vector<std::string>& solvers,
                                        const EvalServiceOptions& o) {
  const auto specs = family_specs(suite, solvers, o);
  JobsProgress progress;
  std::vector<client::JobOutcome> jobs;
  EvalServiceRun run;
  service_cli::with_rpc_errors([&] {
    if (o.workers > 0) {
      embedded::EmbeddedOptions eo;
      eo.workers = o.workers;
      eo.worker_threads = o.worker_threads;
      eo.db_path = o.db;
      eo.model_path = o.model;
      eo.progress = std::ref(progress);
      eo.interrupted = o.interrupted;
      eo.earlier_jobs = [&](const std::vector<v1::JobStatus>& earlier) {
        std::string ids;
        for (const auto& j : earlier) ids += (ids.empty() ? "" : ", ") + std::to_string(j.job_id());
        std::cerr << "note: " << o.db << " holds " << earlier.size() << " unfinished job(s) of an earlier run (" << ids
                  << "), which the workers run too (as they take the queue in order, first)\n";
        progress.earlier_jobs(earlier);
      };
      std::cerr << "embedded coordinator with " << o.workers << " worker process(es)\n";
      embedded::EmbeddedResult result;
      try {
        result = embedded::run_embedded(specs, eo);
      } catch (const client::RpcError&) {
        throw;  // refused spec, token: mapped to exit codes by with_rpc_errors
      } catch (const std::runtime_error& e) {
        throw CommandFailed(e.what(), ExitCode::Failed);  // a worker could not start or every worker died
      }
      jobs = std::move(result.jobs);
      run.interrupted = result.interrupted;
      run.where = result.db_path + " (" + job_range(jobs) + (run.interrupted ? ", cancelled at the interruption" : "") + ")";
    } else {
      service_cli::Connection connection;
      connection.coordinator = o.coordinator;
      connection.token_file = o.token_file;
      connection.tls_ca = o.tls_ca;
      auto client = service_cli::connect(connection);
      client::RunJobsOptions ro;
      ro.model_path = o.model;
      ro.progress = std::ref(progress);
      ro.poll_ms = 250;
      struct StopWaiting {};
      ro.check = [&] {
        if (o.interrupted && o.interrupted()) throw StopWaiting{};
      };
      jobs = client::submit_jobs(client, specs, o.model);
      run.where = o.coordinator + " (" + job_range(jobs) + ")";
      try {
        client::wait_for_jobs(client, jobs, ro);
      } catch (const StopWaiting&) {
        progress.finish();
        run.interrupted = true;
        std::cerr << "stopped waiting: " << job_range(jobs) << " keep running on " << o.coordinator
                  << " (`mapfw watch`, `mapfw results`, `mapfw cancel`)\n";
        jobs.clear();
      }
    }
  });
  progress.finish();

  for (size_t f = 0; f < jobs.size(); ++f) {
    const auto& job = jobs[f];
    if (job.status.state() != v1::DONE && !run.interrupted) {
      std::string failure = "job " + std::to_string(job.job_id) + " (" + suite.families[f].name + ") ended " +
                            proto::job_state_name(job.status.state());
      for (const auto& e : job.status.errors()) failure += ": " + e;
      run.failures.push_back(failure);
    }
    const int horizon = suite.families[f].sim.max_steps;
    auto& records = run.families.emplace_back();
    for (const auto& row : client::in_eval_order(proto::with_defaults(job.spec), job.rows)) {
      // The row's model_hash is the model's content SHA-256 (eval::model_identity, computed by
      // the worker over the weights it ran), the same name the in-process run records.
      // The family is the suite's (the job's family label is the same name).
      auto& r = records.emplace_back(eval::SuiteRecord{suite.name, suite.families[f].name, proto::to_episode_record(row, horizon)});
      // The job's precision is every model row's (a worker that cannot run it fails the shard).
      if (!r.episode.model_hash.empty()) r.episode.precision = job.spec.precision().empty() ? "fp32" : job.spec.precision();
    }
  }
  return run;
}

}  // namespace mapfw::app
