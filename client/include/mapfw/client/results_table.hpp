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

}  // namespace mapfw::client
