#include "mapfw/client/job_runner.hpp"

#include <chrono>
#include <thread>

#include "mapfw/proto/job_spec.hpp"

namespace mapfw::client {

std::vector<JobOutcome> run_jobs(Client& client, const std::vector<v1::JobSpec>& specs, const RunJobsOptions& options) {
  auto jobs = submit_jobs(client, specs, options.model_path);
  wait_for_jobs(client, jobs, options);
  return jobs;
}

std::vector<JobOutcome> submit_jobs(Client& client, const std::vector<v1::JobSpec>& specs, const std::string& model_path) {
  std::string model_hash;
  if (!model_path.empty()) model_hash = client.upload_model(model_path).sha256();
  std::vector<JobOutcome> jobs(specs.size());
  // Every job is submitted before any is waited for, so the workers see one queue.
  for (size_t i = 0; i < specs.size(); ++i) {
    jobs[i].spec = specs[i];
    if (!model_hash.empty())
      for (auto& s : *jobs[i].spec.mutable_solvers())
        if (proto::solver_takes_model(s.name())) s.set_model_hash(model_hash);
    jobs[i].job_id = client.submit(jobs[i].spec).job_id();
  }
  return jobs;
}

void wait_for_jobs(Client& client, std::vector<JobOutcome>& jobs, const RunJobsOptions& options) {
  std::string last;
  while (true) {
    std::vector<v1::JobStatus> statuses;
    std::string key;
    bool all_finished = true;
    for (auto& job : jobs) {
      job.status = client.get(job.job_id);
      all_finished = all_finished && job_finished(job.status.state());
      key += job.status.SerializeAsString();
      statuses.push_back(job.status);
    }
    if (options.progress && key != last) options.progress(statuses);
    last = std::move(key);
    if (all_finished) break;
    if (options.check) options.check();
    std::this_thread::sleep_for(std::chrono::milliseconds(options.poll_ms));
  }
  for (auto& job : jobs) job.rows = client.results(job.job_id);
}

}  // namespace mapfw::client
