#pragma once
// Result rows as users read them: the success-rate table per family x solver x
// agent count (means with 95% confidence intervals), and raw rows as CSV or JSON.
#include <string>
#include <vector>

#include "mapfw/report/results.hpp"
#include "mapfw/v1/service.pb.h"

namespace mapfw::client {

// One summary per family, sorted by family; within a family the rows of
// eval::aggregate (by solver, then agents). The grouping is the report
// layer's summarize_results, the same as `mapfw eval` and `mapfw report` use.
std::vector<report::FamilySummary> group_results(const std::vector<v1::EpisodeRow>& rows);
std::string format_table(const std::vector<report::FamilySummary>& groups);
// report::summary_csv (the report's summary.csv columns).
std::string groups_csv(const std::vector<report::FamilySummary>& groups);
std::string groups_json(const std::vector<report::FamilySummary>& groups);
std::string rows_csv(const std::vector<v1::EpisodeRow>& rows);
std::string rows_json(const std::vector<v1::EpisodeRow>& rows);

// A model is named by the SHA-256 of its weight file (docs/weights.md, "Model
// identity"). A warning naming the rows whose model_hash is anything else (e.g.
// the 16-hex FNV-1a checksum an older in-process `mapfw eval` recorded), which a
// query by SHA-256 would miss; empty when there are none. The rows stay as they are.
std::string model_name_warning(const std::vector<v1::EpisodeRow>& rows);

}  // namespace mapfw::client
