#pragma once
// Result rows as users read them: the success-rate table per family x solver x
// agent count (means with 95% confidence intervals), and raw rows as CSV or JSON.
#include <string>
#include <vector>

#include "mapfw/core/metrics.hpp"
#include "mapfw/v1/service.pb.h"

namespace mapfw::client {

struct ResultGroup {
  std::string family, solver;
  int agents = 0;
  int episodes = 0;
  Summary csr, isr, soc, makespan;
};

// Sorted by family, solver, agents.
std::vector<ResultGroup> group_results(const std::vector<v1::EpisodeRow>& rows);
std::string format_table(const std::vector<ResultGroup>& groups);
std::string groups_csv(const std::vector<ResultGroup>& groups);
std::string groups_json(const std::vector<ResultGroup>& groups);
std::string rows_csv(const std::vector<v1::EpisodeRow>& rows);
std::string rows_json(const std::vector<v1::EpisodeRow>& rows);

}  // namespace mapfw::client
