#pragma once
// The results report: one self-contained HTML page (inline CSS and SVG, no
// scripts, nothing fetched from the network) with, per family, success rate,
// SoC and makespan against agents (one line per solver, 95% confidence bands)
// and a table; plus the same numbers as CSV.
#include <string>
#include <utility>
#include <vector>

#include "mapfw/report/results.hpp"

namespace mapfw::report {

struct ReportOptions {
  std::string title = "mapfw results";
  std::string source;  // where the rows came from, shown on the page
  // The run's metadata, shown as a table under the title (mapfw version, date, machine, the
  // suites, horizons, budgets and models of the rows): label -> value, in this order.
  std::vector<std::pair<std::string, std::string>> metadata;
};

std::string render_report_html(const std::vector<FamilySummary>& families, const ReportOptions& options);

struct ReportFiles {
  std::string html, summary_csv, episodes_csv;
};
// Writes <dir>/index.html, <dir>/summary.csv and <dir>/episodes.csv (creating
// dir). Throws std::runtime_error naming a file it cannot write.
ReportFiles write_report(const std::vector<eval::SuiteRecord>& rows, const std::string& dir, const ReportOptions& options);

}  // namespace mapfw::report
