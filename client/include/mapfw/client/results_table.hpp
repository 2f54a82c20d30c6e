#pragma once
// Result rows as users read them: raw rows as CSV or JSON. The success-rate table of
// `mapfw results` is the report layer's (report::summarize_results over the rows as records,
// proto::to_suite_record), so this client of the protocol links no solver, model or report.
#include <string>
#include <vector>

#include "mapfw/v1/service.pb.h"

namespace mapfw::client {

std::string rows_csv(const std::vector<v1::EpisodeRow>& rows);
std::string rows_json(const std::vector<v1::EpisodeRow>& rows);

// A model is named by a SHA-256, of its content (docs/weights.md, "Model
// identity"; older rows: of its weight file). A warning naming the rows whose model_hash is anything else (e.g.
// the 16-hex FNV-1a checksum an older in-process `mapfw eval` recorded), which a
// query by SHA-256 would miss; empty when there are none. The rows stay as they are.
std::string model_name_warning(const std::vector<v1::EpisodeRow>& rows);

// How a job's results are marked wherever they are summarised when they are not all of it: ""
// for a job that is done with every episode stored, else e.g. " [cancelled: 120 of 400 episodes
// stored, 30%]" (also queued, running, failed), so that a partial table is never read as a whole one.
std::string partial_job_mark(const v1::JobStatus& status);

}  // namespace mapfw::client
