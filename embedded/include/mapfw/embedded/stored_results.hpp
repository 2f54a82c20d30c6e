#pragma once
// Episode rows read straight from a coordinator's results database (the SQLite
// file of `mapfw serve --db` or `mapfw eval --workers N --db`), as the report
// layer's rows: `mapfw report --db FILE [--job ID]`.
#include <cstdint>
#include <string>
#include <vector>

#include "mapfw/eval/episode_results.hpp"

namespace mapfw::embedded {

// The rows of the eval jobs `job_ids` (in that order), or of every eval job in the file (in job
// order) when it is empty. Each row's suite is its job's name and max_steps its job's horizon.
// Jobs are never merged into one cell silently: where two of the jobs read have a family of the
// same name, each one's family is labelled with its job ("random (job 3)"), and a job that is not
// done with every episode stored has its families marked (client::partial_job_mark). Throws
// InputError naming the file when it does not exist, a job is unknown or not an eval job.
std::vector<eval::SuiteRecord> read_stored_results(const std::string& db_path, const std::vector<int64_t>& job_ids = {});

// One line per eval job read as above: "job 3: quick, horizon 128, time_limit_ms 1000, solvers
// pibt,greedy, done", the run's metadata that the episode rows do not carry (the budget).
std::vector<std::string> stored_job_lines(const std::string& db_path, const std::vector<int64_t>& job_ids = {});

}  // namespace mapfw::embedded
