#pragma once
// Submit several jobs to a coordinator and wait for all of them: what
// `mapfw eval --workers N` (embedded coordinator) and `mapfw eval
// --coordinator HOST:PORT` (a running one) share.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mapfw/client/client.hpp"

namespace mapfw::client {

struct JobOutcome {
  int64_t job_id = 0;
  v1::JobSpec spec;         // as submitted (model hashes filled in)
  v1::JobStatus status;     // the final one
  std::vector<v1::EpisodeRow> rows;  // in episode order
};

struct RunJobsOptions {
  std::string model_path;  // uploaded first; its hash goes to every mapfw-* solver
  int poll_ms = 100;
  // Called whenever any job's status changed, with every job's latest status.
  std::function<void(const std::vector<v1::JobStatus>&)> progress;
  // Called on every poll; throws to give up (e.g. every worker process died).
  std::function<void()> check;
};

// Throws RpcError when a call fails (a refused spec: INVALID_ARGUMENT naming the field).
std::vector<JobOutcome> run_jobs(Client& client, const std::vector<v1::JobSpec>& specs, const RunJobsOptions& options = {});

// The two halves of run_jobs: submit every spec (uploading the model first),
// then wait for all of them and fetch their rows.
std::vector<JobOutcome> submit_jobs(Client& client, const std::vector<v1::JobSpec>& specs, const std::string& model_path);
void wait_for_jobs(Client& client, std::vector<JobOutcome>& jobs, const RunJobsOptions& options);

}  // namespace mapfw::client
