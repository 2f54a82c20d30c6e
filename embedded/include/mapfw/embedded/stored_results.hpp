#pragma once
// Episode rows read straight from a coordinator's results database (the SQLite
// file of `mapfw serve --db` or `mapfw eval --workers N --db`), as the report
// layer's rows: `mapfw report --db FILE [--job ID]`.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mapfw/eval/episode_results.hpp"

namespace mapfw::embedded {

// The rows of one eval job, or of every eval job in the file (in job order).
// Each row's suite is its job's name and max_steps its job's horizon. Throws
// InputError naming the file when it does not exist, the job is unknown or not
// an eval job.
std::vector<eval::SuiteRecord> read_stored_results(const std::string& db_path, std::optional<int64_t> job_id = {});

}  // namespace mapfw::embedded
